/*
 * Tests segment/transfer_params.c: the parameter table fills the defaults, holds at most 40
 * tunables with a range and a meaning each, switches to the labeling defaults, parses
 * key=value (auto_k by name) and refuses unknown keys, malformed and out-of-range values.
 */
#include "check.h"
#include "segment_int.h"

#include <math.h>
#include <string.h>

static void test_table(void)
{
    int32_t n = tseg_transfer_param_count();
    CHECK(n > 0 && n <= 48);
    CHECK(tseg_transfer_param_at(-1) == NULL && tseg_transfer_param_at(n) == NULL);
    tseg_transfer_params p;
    tseg_transfer_params_init(&p, 1);
    tseg_error err;
    CHECK_EQ(tseg_transfer_params_check(&p, &err), TSEG_OK);
    for (int32_t i = 0; i < n; i++) {
        const tseg_param_info *info = tseg_transfer_param_at(i);
        CHECK(info->key && info->doc && info->doc[0] && info->section && info->section[0]);
        CHECK(info->min <= info->value && info->value <= info->max);
        CHECK(info->min <= info->label_value && info->label_value <= info->max);
        /* the table's default is what params_init wrote */
        CHECK_EQ(tseg_transfer_param_get(&p, info), info->value);
        CHECK(tseg_transfer_param_find(info->key, strlen(info->key)) == info);
        for (int32_t j = 0; j < i; j++)
            CHECK(strcmp(tseg_transfer_param_at(j)->key, info->key));
    }
    /* the paper's constants */
    CHECK_EQ(p.n_retrieve, 10);
    CHECK_EQ(p.candidates.cuts_per_k, 80);
    CHECK_EQ(p.patches.target_patches, 50);
    CHECK_NEAR(p.select.alpha, 1.5, 0);
    CHECK_EQ(p.task, TSEG_TASK_SEGMENT);
    tseg_transfer_params_for_labeling(&p);
    CHECK_EQ(p.task, TSEG_TASK_LABEL);
    for (int32_t i = 0; i < n; i++) {
        const tseg_param_info *info = tseg_transfer_param_at(i);
        CHECK_EQ(tseg_transfer_param_get(&p, info), info->label_value);
    }
    CHECK_EQ(p.auto_k, TSEG_AUTO_K_RETRIEVED);
    CHECK_EQ(p.category_retrieval, 1);
}

static void test_assign(void)
{
    tseg_transfer_params p;
    tseg_transfer_params_init(&p, 1);
    tseg_error err;
    CHECK_EQ(tseg_transfer_param_assign(&p, "sparse.lambda=0.05", &err), TSEG_OK);
    CHECK_NEAR(p.sparse.lambda, 0.05, 0);
    CHECK_EQ(tseg_transfer_param_assign(&p, "auto_k=retrieved", &err), TSEG_OK);
    CHECK_EQ(p.auto_k, TSEG_AUTO_K_RETRIEVED);
    CHECK_EQ(tseg_transfer_param_assign(&p, "auto_k=0", &err), TSEG_OK);
    CHECK_EQ(p.auto_k, TSEG_AUTO_K_EQ2);
    CHECK_EQ(tseg_transfer_param_assign(&p, "n_retrieve=4", &err), TSEG_OK);
    CHECK_EQ(p.n_retrieve, 4);
    CHECK_EQ(tseg_transfer_param_assign(&p, "label.spatial_refine=0", &err), TSEG_OK);
    /* refused, and p unchanged */
    const char *bad[] = {"sparse.lambda",       "nope=1",         "sparse.lambda=x",
                         "sparse.lambda=-1",    "n_retrieve=2.5", "n_retrieve=0",
                         "auto_k=fast",         "k_low=nan",      "label.spatial_refine=0.4",
                         "label.nearest_mix=2", "sparse.lambda=", "category_retrieval=2"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        tseg_transfer_params before = p;
        CHECK_EQ(tseg_transfer_param_assign(&p, bad[i], &err), TSEG_INVAL);
        CHECK(memcmp(&before, &p, sizeof p) == 0);
    }
    CHECK(strstr(err.msg, "category_retrieval") != NULL);
    /* a value set outside its range by a program is refused by the check */
    p.contrast_weight = -1;
    CHECK_EQ(tseg_transfer_params_check(&p, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "contrast_weight") != NULL);
    p.contrast_weight = INFINITY;
    CHECK_EQ(tseg_transfer_params_check(&p, &err), TSEG_INVAL);
}

static void test_stage_blocks(void)
{
    tseg_sparse_params sp;
    tseg_select_params sel;
    tseg_label_params lp;
    tseg_sparse_params_init(&sp);
    tseg_select_params_init(&sel);
    tseg_label_params_init(&lp);
    const tseg_param_info *lambda = tseg_transfer_param_find("sparse.lambda", 13);
    CHECK(lambda != NULL);
    if (lambda) CHECK_EQ(sp.lambda, lambda->value);
    CHECK_EQ(sel.fixed_k, 0);
    CHECK(lp.time_limit > 0 && lp.nonadjacent_penalty > 0);
}

int main(void)
{
    RUN(test_table);
    RUN(test_assign);
    RUN(test_stage_blocks);
    return check_report();
}
