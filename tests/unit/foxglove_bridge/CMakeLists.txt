# Unit tests of the Foxglove bridge's logic (rockex_foxglove_bridge) and the
# derived scene (rockex_scene): no network, no DDS participant.
rockex_test(NAME foxglove_protocol_test SOURCES protocol_test.cc DEPS rockex_foxglove_bridge)
rockex_test(NAME foxglove_bridge_core_test SOURCES bridge_core_test.cc DEPS rockex_foxglove_bridge)
rockex_test(NAME foxglove_rig_feed_test SOURCES rig_feed_test.cc DEPS rockex_foxglove_bridge rockex_dds)
