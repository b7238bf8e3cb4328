/*
 * api_int.h - what the library's own users inside the project share with api/transeg.c:
 * the retrieval of a transfer's query from the database, as the transfer's parameters ask
 * for it. Not installed (the public API is transeg.h); the CLI and the tests use it.
 */
#ifndef TSEG_API_INT_H
#define TSEG_API_INT_H

#include "tseg_index.h"
#include "tseg_segment.h"

/*
 * The retrieved shapes of tx->signature (prepare must have run): the request from
 * tx->params (n_retrieve, category_retrieval, the task's segmentation kind and labels,
 * unexplained_quantile) with exclude_shape_id left out (0 = none), filled by
 * tseg_index_retrieve into *out (owned; tseg_retrieval_free, or move it into the transfer).
 */
tseg_status tseg_api_retrieve(tseg_store *store, const tseg_nn_index *index,
                              const tseg_transfer *tx, int64_t exclude_shape_id,
                              tseg_retrieval *out, tseg_error *err);

#endif /* TSEG_API_INT_H */
