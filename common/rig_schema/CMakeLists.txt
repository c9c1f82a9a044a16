# rockex_rig_schema: the one source of a rig's channels (DDS topic, type, IDL
# text as the omgidl schema), shared by the recorder's MCAP files and the
# Foxglove bridge's live channels. Opens no participant.
rockex_library(NAME rockex_rig_schema SOURCES rig_schema.cc
  DEPS rockex_dds rockex_idl_text rockex_idl)
