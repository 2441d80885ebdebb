bondlab_add_test(campaign_tests SOURCES plan_test.cpp run_test.cpp trends_test.cpp LIBRARIES bondlab::campaign)
