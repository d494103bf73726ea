# The one executable, `myxo`, with CLI11 subcommands.
find_package(CLI11 REQUIRED)
add_executable(myxo main.cpp commands.cpp sweep_command.cpp progress.cpp)
target_link_libraries(myxo PRIVATE myxo_tools myxo_pipeline myxo_render myxo_analysis CLI11::CLI11)
target_sources(myxo PRIVATE produce_command.cpp)  # myxo produce, myxo gallery
