# The simulator: orchard generation, the Bullet world, the robot in it, rendering, D435 noise,
# labels, datasets and exports. Bullet stays behind world_impl.h.
pomona_library(sim PRIVATE_HEADERS grid.h world_impl.h SOURCES
  backdrop.cc
  camera_rig.cc
  coco_rle.cc
  colour_camera.cc
  d435_noise.cc
  dataset_writer.cc
  image_io.cc
  labels.cc
  memory_estimate.cc
  mesh_builder.cc
  orchard.cc
  orchard_export.cc
  orchard_generator.cc
  renderer.cc
  sim_robot.cc
  stem_pendulum.cc
  world.cc
)
target_include_directories(pomona_sim PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(pomona_sim
  PUBLIC pomona::common nlohmann_json::nlohmann_json
  PRIVATE ${BULLET_LIBRARIES} assimp::assimp OpenGL::OpenGL OpenGL::EGL ${OpenCV_LIBS} PNG::PNG spdlog::spdlog)
