-- 003_boundary_stats.sql - where the humans cut: per human segmentation, the boundary
-- statistics of describe/boundary.c (tseg_describe_boundary_stats).
--
-- data holds 2 * n_cells float64 LE: per edge cell the mesh's interior edge length, then the
-- length the segmentation's boundaries take there, both over the mesh's total interior edge
-- length. The transfer's boundary prior pools them over the retrieved shapes. Segmentations
-- stored before this migration have no row until `transeg ingest` of their source adds it.

CREATE TABLE boundary_stats (
    segmentation_id INTEGER PRIMARY KEY REFERENCES segmentations(id) ON DELETE CASCADE,
    n_cells         INTEGER NOT NULL CHECK (n_cells > 0),
    data            BLOB NOT NULL
);
