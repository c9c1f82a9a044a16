# Support for integration and system tests: child processes, paths, domains.
add_library(rockex_test_support STATIC support.cc)
target_include_directories(rockex_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(rockex_test_support PUBLIC rockex_util)
target_compile_options(rockex_test_support PRIVATE ${ROCKEX_WARNINGS})
rockex_test(NAME test_domain_test SOURCES test_domain_test.cc DEPS rockex_test_support)
