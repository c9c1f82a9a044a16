# rockex_sim: the rig simulator's physics (Box2D granular pit, rock, kinematic
# bucket) and its PNG renderer. No logging, no DDS.
rockex_library(NAME rockex_sim
  SOURCES polygon.cc rock.cc bucket.cc config.cc scenario.cc soil_cache.cc world.cc
          render.cc png_writer.cc
  DEPS box2d::box2d PNG::PNG)
