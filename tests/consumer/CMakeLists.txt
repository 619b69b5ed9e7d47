# A separate project that uses an installed Pomona: find_package(pomona CONFIG), link
# pomona::episode, run one episode of a scenario through the public API.
cmake_minimum_required(VERSION 3.22)
project(pomona_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(pomona 0.1 CONFIG REQUIRED)
add_executable(harvest_one harvest_one.cc)
target_link_libraries(harvest_one PRIVATE pomona::episode)
