# Scenario files (TOML, user units) -> Scenario (SI): the schema (the core's keys and the force
# laws'), reading and checking.
find_package(tomlplusplus 3 REQUIRED)
add_library(myxo_scenario STATIC src/schema.cpp src/read.cpp src/input_text.cpp src/check.cpp src/key_table.cpp)
target_include_directories(myxo_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_scenario PUBLIC myxo_core myxo_forces PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(myxo_scenario PRIVATE
  MYXO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
