# arm: the Dobot Magician's serial protocol, a POSIX termios link, the client, a simulated arm on a pseudo-terminal,
# the execution of planned grasps and calibration sessions. No torch.
grasp_library(arm
  SOURCES dobot_protocol.cc serial_port.cc dobot_client.cc dobot_client_io.cc sim_arm.cc sim_arm_link.cc sim_arm_io.cc
          execute.cc calibration_session.cc session_request.cc sim_execute.cc interrupts.cc
  PUBLIC grasp::pipeline grasp::calibrate grasp::core nlohmann_json::nlohmann_json Threads::Threads opencv_videoio)
