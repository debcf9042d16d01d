# sim: the simulator (synthetic scenes, ray-cast renderer, depth sensor model, dataset writer) and the
# exact-geometry judge of grasps against a scene. Above detect (it writes labelled rectangles), below nothing else.
# scene.cc generation and grasp families, render.cc ray casting, sensor model and labels, scene_io.cc JSON,
# dataset_writer.cc the dataset on disk; sampling.h is internal.
grasp_library(sim SOURCES scene.cc render.cc scene_io.cc dataset_writer.cc grasp_truth.cc PUBLIC grasp::detect
  HEADERS synth.h grasp_truth.h)
