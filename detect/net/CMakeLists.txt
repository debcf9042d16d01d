
add_library(detect_net darknet.cc rotation_conv.cc grasp_net.cc grasp_loss.cc detector.cc trainer.cc)
target_link_libraries(detect_net PUBLIC detect_core ${TORCH_LIBRARIES})
# Torch's exported flags include -D_GLIBCXX_USE_CXX11_ABI; keep them on this target only.
target_compile_options(detect_net PRIVATE -Wno-unused-parameter)
