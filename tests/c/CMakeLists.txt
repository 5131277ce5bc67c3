# C tests: one small executable per module of libedmd (see each test_*.c for what it checks),
# linked against the static library with the project's warning and sanitizer flags. The
# internal headers (libedmd/src) are visible, so the queue, grid, prediction and collision
# modules can be tested directly. No framework: the assertion macros are in check.h, and a
# test exits nonzero when any check failed.

set(EDMD_C_TESTS queue predict collide ledger run tc errors init determinism)

foreach(name ${EDMD_C_TESTS})
  add_executable(test_${name} test_${name}.c)
  target_link_libraries(test_${name} PRIVATE edmd::edmd_static edmd_build_flags GSL::gsl)
  target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR}/libedmd/src)
  set_target_properties(test_${name} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                        C_EXTENSIONS OFF)
endforeach()

# test_ledger takes the number of disc-disc collisions of its long elastic run: the issue's
# 10^7 normally, 2 x 10^5 under the sanitizers (which slow the engine down some 10-20x).
if(EDMD_SANITIZE)
  set(EDMD_TEST_LEDGER_COLLISIONS 200000)
else()
  set(EDMD_TEST_LEDGER_COLLISIONS 10000000)
endif()

foreach(name ${EDMD_C_TESTS})
  if(name STREQUAL "ledger")
    add_test(NAME c_${name} COMMAND test_${name} ${EDMD_TEST_LEDGER_COLLISIONS})
  else()
    add_test(NAME c_${name} COMMAND test_${name})
  endif()
endforeach()

# The prediction once more against brute force through the plain C candidate loop: a second
# static library built with EDMD_NO_SIMD (where the compiler has SSE2, the fast scan tests two
# candidates at a time; both paths must give the same results).
file(GLOB _edmd_lib_sources ${PROJECT_SOURCE_DIR}/libedmd/src/*.c)
add_library(edmd_static_scalar STATIC EXCLUDE_FROM_ALL ${_edmd_lib_sources})
target_compile_definitions(edmd_static_scalar PRIVATE EDMD_NO_SIMD)
target_include_directories(edmd_static_scalar PUBLIC ${PROJECT_SOURCE_DIR}/libedmd/include)
target_link_libraries(edmd_static_scalar PRIVATE GSL::gsl edmd_build_flags)
find_library(_edmd_libm m)
if(_edmd_libm)
  target_link_libraries(edmd_static_scalar PUBLIC ${_edmd_libm})
endif()
set_target_properties(edmd_static_scalar PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                      C_EXTENSIONS OFF)
target_compile_options(edmd_static_scalar PRIVATE
  $<$<C_COMPILER_ID:GNU,Clang,AppleClang>:-fno-math-errno -fno-trapping-math>)
add_executable(test_predict_scalar test_predict.c)
target_link_libraries(test_predict_scalar PRIVATE edmd_static_scalar edmd_build_flags GSL::gsl)
target_include_directories(test_predict_scalar PRIVATE ${PROJECT_SOURCE_DIR}/libedmd/src)
set_target_properties(test_predict_scalar PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                      C_EXTENSIONS OFF)
add_test(NAME c_predict_scalar COMMAND test_predict_scalar)

# The queue once more with keys of any sign (its interface takes any double).
add_test(NAME c_queue_signed COMMAND test_queue 1000000 --signed)

get_property(_edmd_c_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${_edmd_c_tests} PROPERTIES TIMEOUT 600 LABELS "c")
