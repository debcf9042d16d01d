# sim: every simulator: synthetic scenes (ray-cast renderer, depth sensor model, dataset writer), the exact-geometry
# judge of grasps against a scene, and hand-eye recordings of a marker on a simulated arm (synth_recording). Above
# detect (it writes labelled rectangles) and calibrate (it writes recordings); the simulated Dobot itself is in arm/
# (it speaks the arm's serial protocol), and the simulated camera of calibration sessions beside it.
# scene.cc generation and grasp families, render.cc ray casting, sensor model and labels, scene_io.cc JSON
# (synth_io.h), dataset_writer.cc the dataset on disk (dataset_writer_io.cc its JSON files); sampling.h and
# dataset_writer_io.h are internal.
grasp_library(sim SOURCES scene.cc render.cc scene_io.cc dataset_writer.cc dataset_writer_io.cc grasp_truth.cc
                          synth_recording.cc
  PUBLIC grasp::detect grasp::calibrate
  HEADERS synth.h synth_io.h grasp_truth.h synth_recording.h)
