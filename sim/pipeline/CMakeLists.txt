# Scenario -> population -> simulation -> frames -> trajectory and summary.
find_package(nlohmann_json 3 REQUIRED)
add_library(myxo_pipeline STATIC setup.cpp runner.cpp run_lock.cpp)
target_include_directories(myxo_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_pipeline PUBLIC myxo_scenario myxo_run myxo_init myxo_io myxo_analysis
  PRIVATE nlohmann_json::nlohmann_json)
