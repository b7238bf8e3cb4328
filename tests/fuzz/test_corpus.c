/*
 * Replays one fuzz target's committed corpus (fuzz/corpus/<target>/: the seeds and every
 * crash input fixed since) in the ordinary build, so CI checks every parser's contract on
 * them without clang: TSEG_FUZZ_SOURCE is the target's source (it defines
 * LLVMFuzzerTestOneInput and aborts on a breach), TSEG_FUZZ_CORPUS its corpus folder.
 */
#include TSEG_FUZZ_SOURCE

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int replay(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    size_t cap = 1 << 16, n = 0;
    uint8_t *data = malloc(cap);
    size_t got;
    while (data && (got = fread(data + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            uint8_t *grown = realloc(data, cap *= 2);
            if (!grown) break;
            data = grown;
        }
    }
    fclose(f);
    if (!data) return -1;
    LLVMFuzzerTestOneInput(data, n);
    free(data);
    return 0;
}

/* Without arguments: the committed corpus. "test_<target>_corpus DIR" replays DIR instead
   (e.g. a long run's build-fuzz/found/<target>, for line coverage). */
int main(int argc, char **argv)
{
    const char *corpus = argc > 1 ? argv[1] : TSEG_FUZZ_CORPUS;
    DIR *dir = opendir(corpus);
    if (!dir) {
        fprintf(stderr, "%s: cannot open the corpus folder\n", corpus);
        return 1;
    }
    int n = 0, bad = 0;
    struct dirent *e;
    while ((e = readdir(dir)) != NULL) {
        if (e->d_name[0] == '.') continue;
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", corpus, e->d_name);
        if (replay(path) != 0) {
            fprintf(stderr, "%s: cannot read\n", path);
            bad++;
        }
        n++;
    }
    closedir(dir);
    printf("%d corpus inputs replayed, %d unreadable\n", n, bad);
    return n > 0 && bad == 0 ? 0 : 1;
}
