# sim: the simulator (synthetic scenes, ray-cast renderer, depth sensor model, dataset writer) and the
# exact-geometry judge of grasps against a scene. Above detect (it writes labelled rectangles), below nothing else.
grasp_library(sim SOURCES synth.cc grasp_truth.cc PUBLIC grasp::detect)
