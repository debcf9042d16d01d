# detect_net: the REM network in libtorch, training and inference. Torch's headers and flags stay private to it
# (-D_GLIBCXX_USE_CXX11_ABI among them): the installed headers (HEADERS) include no libtorch; darknet.h,
# rotation_conv.h, grasp_net.h, grasp_loss.h, model_file.h and checkpoint.h are internal (tests of them link torch themselves).
# study_io.h (study.cc's JSON) is internal too.
grasp_library(detect_net DIR detect/net
  SOURCES config.cc config_io.cc darknet.cc rotation_conv.cc grasp_net.cc grasp_loss.cc model_file.cc checkpoint.cc
          detector.cc trainer.cc train_config.cc trainer_io.cc train_data.cc study.cc study_io.cc bench.cc bench_io.cc
          training_run.cc inference.cc study_slurm.cc study_slurm_io.cc distributed.cc
  PUBLIC grasp::detect
  PRIVATE ${TORCH_LIBRARIES}
  HEADERS config.h config_io.h detector.h trainer.h trainer_io.h study.h bench.h bench_io.h training_run.h inference.h study_slurm.h)
target_compile_options(grasp_detect_net PRIVATE -Wno-unused-parameter)
# Data-parallel training (distributed.cc): libtorch's c10d Gloo process group, whose header needs USE_C10D_GLOO, and
# Gloo itself (Debian's libgloo-dev; libtorch_cpu links it).
find_library(GLOO_LIBRARY gloo REQUIRED)
set_source_files_properties(distributed.cc DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
target_link_libraries(grasp_detect_net PRIVATE ${GLOO_LIBRARY})
# <torch/torch.h> alone takes 25-40 s to parse on a two-core machine, about 90 % of each of its translation units'
# compile: parsed once, as a precompiled header, for the sources that include libtorch (the others skip it).
target_precompile_headers(grasp_detect_net PRIVATE <torch/torch.h>)
set_source_files_properties(config.cc config_io.cc train_config.cc trainer_io.cc train_data.cc study.cc study_io.cc
                            bench.cc training_run.cc inference.cc study_slurm.cc study_slurm_io.cc DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                            PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
