# A3N: the region proposal network and the grasp network (libtorch), their training and the
# dataset reader. Only the files here include torch.
add_library(pomona_a3n
  dataset.cc
  rpn_net.cc
  rpn_train.cc
  training.cc
)
add_library(pomona::a3n ALIAS pomona_a3n)
target_link_libraries(pomona_a3n PUBLIC pomona::common ${TORCH_LIBRARIES} PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
