add_executable(flowarrest main.cpp demo_command.cpp)
target_link_libraries(flowarrest PRIVATE flowarrest_engine CLI11::CLI11)
