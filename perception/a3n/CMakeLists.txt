# A3N: the networks, their training and evaluation, the dataset reader. The only target that
# links libtorch.
pomona_library(a3n SOURCES
  a3n_perception.cc
  dataset.cc
  evaluation.cc
  grasp_train.cc
  grasp_net.cc
  model_file.cc
  rpn_net.cc
  rpn_train.cc
  training.cc
)
target_link_libraries(pomona_a3n PUBLIC pomona::perception ${TORCH_LIBRARIES}
                      PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
