# clients: command-line programs. Depend on api (and through it on core) only.
find_package(CLI11 REQUIRED)
add_executable(gaitopt-models gaitopt_models.cpp)
target_link_libraries(gaitopt-models PRIVATE gaitopt_api CLI11::CLI11)
