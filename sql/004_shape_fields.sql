-- 004_shape_fields.sql - what the describe context of a stored shape computed from the whole
-- mesh and costs the most to recompute: the shape diameter and the centricity per face and
-- the longest geodesic distance (describe/context.c). An ingest that adds segmentations or
-- labels to a stored shape builds its context from this row
-- (tseg_describe_context_create_from_fields) instead of casting the rays and marching the
-- geodesic fields again.
--
-- params_key is the ingest's key of the describe parameters (tseg_describe_fields_key, which
-- includes the fields' code version) and of the repaired mesh; a row of another key is
-- ignored and replaced. data holds 2 * n_faces float64 LE in the stored face order: the
-- filled raw shape diameter of each triangle, then its centricity. Shapes stored before this
-- migration have no row until an ingest describes them.

CREATE TABLE shape_fields (
    shape_id     INTEGER PRIMARY KEY REFERENCES shapes(id) ON DELETE CASCADE,
    params_key   INTEGER NOT NULL,
    max_geodesic REAL NOT NULL CHECK (max_geodesic > 0),
    data         BLOB NOT NULL
);
