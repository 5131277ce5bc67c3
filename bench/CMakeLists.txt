add_executable(edmd_bench edmd_bench.c)
target_link_libraries(edmd_bench PRIVATE edmd::edmd_static edmd_build_flags GSL::gsl)
set_target_properties(edmd_bench PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)

# Soak benchmark: 1e9 collisions at packing fraction 0.70, drift, overlap and memory over time.
add_executable(edmd_soak soak.c)
target_link_libraries(edmd_soak PRIVATE edmd::edmd_static edmd_build_flags GSL::gsl)
set_target_properties(edmd_soak PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)

# Memory latency and misses in flight on this machine (bench/README.md, large systems).
add_executable(edmd_memlat memlat.c)
target_include_directories(edmd_memlat PRIVATE ${PROJECT_SOURCE_DIR}/libedmd/src)
target_link_libraries(edmd_memlat PRIVATE edmd::edmd_static edmd_build_flags)
set_target_properties(edmd_memlat PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)

# Lazy deletion against the engine's decrease-key, the event queue alone (bench/README.md).
add_executable(edmd_queue_bench queue_bench.c)
target_include_directories(edmd_queue_bench PRIVATE ${PROJECT_SOURCE_DIR}/libedmd/src)
target_link_libraries(edmd_queue_bench PRIVATE edmd::edmd_static edmd_build_flags m)
set_target_properties(edmd_queue_bench PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)

# 64-byte disc records against struct-of-arrays, the neighbour test alone (bench/README.md).
add_executable(edmd_layout_bench layout_bench.c)
target_include_directories(edmd_layout_bench PRIVATE ${PROJECT_SOURCE_DIR}/libedmd/src)
target_link_libraries(edmd_layout_bench PRIVATE edmd::edmd_static edmd_build_flags m)
set_target_properties(edmd_layout_bench PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)

if(EDMD_BUILD_TESTS)
  # The engine's queue pops the sequence an independent lazy-deletion queue pops, with
  # deferred inserts on and off (edmd_queue_bench exits 1 when the sequences differ).
  add_test(NAME c_queue_vs_lazy COMMAND edmd_queue_bench --n 3000 --events 300000 --rounds 1 --defer 1 --lazy list)
  add_test(NAME c_queue_vs_lazy_chunks COMMAND edmd_queue_bench --n 3000 --events 300000 --rounds 1 --defer 0 --lazy chunks)
  set_tests_properties(c_queue_vs_lazy c_queue_vs_lazy_chunks PROPERTIES TIMEOUT 600 LABELS "c")
endif()
