# index/: the SQLite store and the FLANN index. The schema is embedded from sql/.
file(GLOB TSEG_INDEX_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
set(TSEG_SCHEMA_C ${CMAKE_CURRENT_BINARY_DIR}/schema_sql.c)
file(GLOB TSEG_SQL_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sql/*.sql)
add_custom_command(
  OUTPUT ${TSEG_SCHEMA_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${TSEG_SCHEMA_C} -DSQL_DIR=${PROJECT_SOURCE_DIR}/sql
          -P ${PROJECT_SOURCE_DIR}/sql/embed.cmake
  DEPENDS ${TSEG_SQL_FILES} ${PROJECT_SOURCE_DIR}/sql/embed.cmake)
tseg_module(tseg_index ${TSEG_INDEX_SOURCES} ${TSEG_SCHEMA_C})
target_include_directories(tseg_index SYSTEM PRIVATE ${SQLITE3_INCLUDE_DIR} ${FLANN_INCLUDE_DIR})
target_link_libraries(tseg_index PUBLIC tseg_describe tseg_mesh tseg_core
                      PRIVATE ${SQLITE3_LIBRARY} ${FLANN_LIBRARY} ${LZ4_LIBRARY} Threads::Threads)
