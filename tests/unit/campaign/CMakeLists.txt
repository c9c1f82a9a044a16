rockex_test(NAME campaign_plan_test SOURCES plan_test.cc DEPS rockex_campaign)
