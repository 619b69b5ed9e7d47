add_library(pomona_sim
  camera_rig.cc
  coco_rle.cc
  d435_noise.cc
  dataset_writer.cc
  image_io.cc
  labels.cc
  mesh_builder.cc
  orchard.cc
  orchard_export.cc
  orchard_generator.cc
  renderer.cc
  sim_robot.cc
  world.cc
)
add_library(pomona::sim ALIAS pomona_sim)
target_include_directories(pomona_sim PUBLIC ${BULLET_INCLUDE_DIRS})
target_link_libraries(pomona_sim
  PUBLIC pomona::common nlohmann_json::nlohmann_json
  PRIVATE ${BULLET_LIBRARIES} assimp::assimp OpenGL::OpenGL OpenGL::EGL ${OpenCV_LIBS})
