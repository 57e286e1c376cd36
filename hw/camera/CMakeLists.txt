# hw/camera: a camera over cv::VideoCapture, ArUco marker detection and pose (OpenCV 4.6 from
# Debian: libopencv-dev, libopencv-contrib-dev for cv::aruco), feeding hw/tracker.h.
find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs calib3d videoio aruco)
if(NOT OpenCV_FOUND)
  # scripts/setup.sh installs it; without it there is no camera driver (and no hw_camera_tests).
  message(STATUS "OpenCV 4 with aruco not found (libopencv-dev libopencv-contrib-dev): skipping hw/camera")
  return()
endif()
if(NOT TARGET sortie::opencv)
  add_library(sortie::opencv INTERFACE IMPORTED)
  target_include_directories(sortie::opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(sortie::opencv INTERFACE opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d
                                                 opencv_videoio opencv_aruco)
endif()
file(GLOB SORTIE_HW_CAMERA_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
sortie_library(sortie_hw_camera SOURCES ${SORTIE_HW_CAMERA_SOURCES}
               DEPS sortie_hw sortie::opencv tomlplusplus::tomlplusplus)
