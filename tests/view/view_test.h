/*
 * view_test.h - helpers shared by the view tests: a whole file as a NUL-terminated string, and
 * how often a text holds a needle.
 */
#ifndef TSEG_VIEW_TEST_H
#define TSEG_VIEW_TEST_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The file's bytes with a NUL after them (free with free); NULL when it cannot be read. */
static char *read_all(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)n + 1);
    if (text && fread(text, 1, (size_t)n, f) != (size_t)n) n = 0;
    if (text) text[n] = 0;
    fclose(f);
    return text;
}

/* Occurrences of needle in text (overlapping ones too). */
static int count(const char *text, const char *needle)
{
    int n = 0;
    for (const char *p = strstr(text, needle); p; p = strstr(p + 1, needle))
        n++;
    return n;
}

#endif
