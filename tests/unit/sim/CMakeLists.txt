# Unit tests of rockex_sim (small pits, see SmallTestConfig, to stay fast).
rockex_test(NAME sim_polygon_test SOURCES polygon_test.cc DEPS rockex_sim)
rockex_test(NAME sim_rock_test SOURCES rock_test.cc DEPS rockex_sim)
rockex_test(NAME sim_bucket_test SOURCES bucket_test.cc DEPS rockex_sim)
rockex_test(NAME sim_world_test SOURCES world_test.cc DEPS rockex_sim TIMEOUT 300)
rockex_test(NAME sim_render_test SOURCES render_test.cc DEPS rockex_sim)
