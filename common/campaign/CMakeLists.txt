# Capture campaigns: scenarios per condition, verdicts, success statistics,
# and a trial's record from the rig's messages by rig stamps.
rockex_library(NAME rockex_campaign SOURCES plan.cc table.cc trial_record.cc DEPS rockex_idl rockex_util)
