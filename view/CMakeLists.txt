# view/: the HTML pages (mesh viewer, benchmark report), SVG charts and the JSON reader. The
# page scripts (three.js from the pinned npm package in web/, installed by
# scripts/install-deps.sh with `npm ci`, and the viewer's own web/*.js) are embedded into the
# binary at build time, so a page needs nothing but itself.
file(GLOB TSEG_VIEW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
set(TSEG_VIEW_WEB ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(TSEG_THREE ${TSEG_VIEW_WEB}/node_modules/three)
if(NOT EXISTS ${TSEG_THREE}/build/three.module.js)
  message(FATAL_ERROR "three.js is not installed in ${TSEG_VIEW_WEB}/node_modules: run "
                      "scripts/install-deps.sh (it runs `npm ci` in view/web)")
endif()
set(TSEG_VIEW_ASSETS_C ${CMAKE_CURRENT_BINARY_DIR}/view_assets.c)
add_custom_command(
  OUTPUT ${TSEG_VIEW_ASSETS_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${TSEG_VIEW_ASSETS_C} -DWEB_DIR=${TSEG_VIEW_WEB}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake ${TSEG_VIEW_WEB}/viewer.js
          ${TSEG_VIEW_WEB}/report.js ${TSEG_VIEW_WEB}/package-lock.json
          ${TSEG_THREE}/build/three.core.js ${TSEG_THREE}/build/three.module.js
          ${TSEG_THREE}/examples/jsm/controls/OrbitControls.js)
tseg_module(tseg_view ${TSEG_VIEW_SOURCES} ${TSEG_VIEW_ASSETS_C})
# The generated source is one long string per script: no warnings to learn from there.
set_source_files_properties(${TSEG_VIEW_ASSETS_C} PROPERTIES COMPILE_OPTIONS "-w")
target_link_libraries(tseg_view PUBLIC tseg_ingest tseg_mesh tseg_core)
