#!/bin/bash
# Build the CGAL peer of `transeg bench speed` (not part of the main build): needs Debian's
# libcgal-dev (apt-get install libcgal-dev). Writes build/peer/cgal_sdf_segment.
#   bash bench/peer/build.sh          then
#   build/transeg bench speed DB --peer build/peer/cgal_sdf_segment
set -euo pipefail
cd "$(dirname "$0")/../.."
if [ ! -f /usr/include/CGAL/mesh_segmentation.h ]; then
    echo "bench/peer/build.sh: CGAL's headers are missing (apt-get install libcgal-dev)" >&2
    exit 1
fi
mkdir -p build/peer
${CXX:-g++} -std=c++17 -O2 -DNDEBUG -DCGAL_NDEBUG bench/peer/cgal_sdf_segment.cpp \
    -o build/peer/cgal_sdf_segment -lgmp -lmpfr
echo "built build/peer/cgal_sdf_segment"
