# Scenario files (TOML, user units) -> Scenario (SI). Placeholder until implemented.
add_library(myxo_scenario INTERFACE)
target_include_directories(myxo_scenario INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_scenario INTERFACE myxo_core)
