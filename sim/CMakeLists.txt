add_library(pomona_sim
  mesh_builder.cc
  orchard.cc
  orchard_export.cc
  orchard_generator.cc
  world.cc
)
add_library(pomona::sim ALIAS pomona_sim)
target_include_directories(pomona_sim PUBLIC ${BULLET_INCLUDE_DIRS})
target_link_libraries(pomona_sim
  PUBLIC pomona::common nlohmann_json::nlohmann_json
  PRIVATE ${BULLET_LIBRARIES} assimp::assimp)
