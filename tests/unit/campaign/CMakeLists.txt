rockex_test(NAME campaign_plan_test SOURCES plan_test.cc DEPS rockex_campaign)
rockex_test(NAME campaign_trial_record_test SOURCES trial_record_test.cc DEPS rockex_campaign)
rockex_test(NAME campaign_table_test SOURCES table_test.cc DEPS rockex_campaign)
