# Capture campaigns: scenarios per condition, verdicts, success statistics.
rockex_library(NAME rockex_campaign SOURCES plan.cc)
