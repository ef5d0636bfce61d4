# Relation operators on dense similarity grids (pipeline/include/divnav/query/relation_operators.hpp).
# The other query kernels (similarity engine, blend, multi-dot) are tested in test/unit/map with the
# library they are built into (divnav_map).
divnav_test(test_query
  SOURCES relation_operators_test.cpp
  DEPS divnav_map)
divnav_test(test_query_allocation SOURCES relation_operators_allocation_test.cpp
            DEPS divnav_map divnav_test_support divnav_test_malloc_counter
            LABELS nosan)
