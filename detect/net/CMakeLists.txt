# detect_net: the REM network in libtorch, training and inference. Torch's headers and flags stay private to it
# (-D_GLIBCXX_USE_CXX11_ABI among them).
grasp_library(detect_net DIR detect/net
  SOURCES darknet.cc rotation_conv.cc grasp_net.cc grasp_loss.cc detector.cc trainer.cc
  PUBLIC grasp::detect ${TORCH_LIBRARIES})
target_compile_options(grasp_detect_net PRIVATE -Wno-unused-parameter)
