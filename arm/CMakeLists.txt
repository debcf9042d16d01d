# arm: the Dobot Magician's serial protocol, a POSIX termios link, the client, a simulated arm on a pseudo-terminal,
# and the execution of planned grasps. No torch; the kinematics and limits come from calibrate/.
add_library(arm dobot_protocol.cc serial_port.cc dobot_client.cc sim_arm.cc execute.cc calibration_session.cc)
target_include_directories(arm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(arm PUBLIC calibrate detect_core nlohmann_json::nlohmann_json Threads::Threads opencv_videoio)
