/*
 * retrieve.c - a transfer's retrieval from the database (api_int.h): the one place that turns
 * the transfer's parameters into a tseg_retrieval_request for index/.
 *
 * References: method paper Sec. 3 (top-10 retrieval).
 */
#include "api_int.h"

#include <string.h>

tseg_status tseg_api_retrieve(tseg_store *store, const tseg_nn_index *index,
                              const tseg_transfer *tx, int64_t exclude_shape_id,
                              tseg_retrieval *out, tseg_error *err)
{
    if (!tx || !tx->stage_done[TSEG_STAGE_PREPARE]) {
        memset(out, 0, sizeof *out);
        return tseg_error_set(err, TSEG_INVAL, "transfer: retrieve needs 'prepare' first");
    }
    const tseg_transfer_params *p = &tx->params;
    tseg_retrieval_request req;
    memset(&req, 0, sizeof req);
    req.n_shapes = p->n_retrieve;
    req.exclude_shape_id = exclude_shape_id;
    req.same_category = p->category_retrieval;
    req.with_labels = p->task == TSEG_TASK_LABEL;
    req.kind = req.with_labels ? TSEG_SEGMENTATION_LABELS : TSEG_SEGMENTATION_HUMAN;
    req.spread_quantile = p->unexplained_quantile;
    return tseg_index_retrieve(store, index, tx->signature, &req, out, err);
}
