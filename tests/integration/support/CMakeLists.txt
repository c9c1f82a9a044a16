# Support for integration and system tests: child processes, paths, domains.
add_library(rockex_test_support STATIC process.cc)
target_include_directories(rockex_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(rockex_test_support PRIVATE ${ROCKEX_WARNINGS})
