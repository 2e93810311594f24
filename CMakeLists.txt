cmake_minimum_required(VERSION 3.16)
project(neurodyn LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# ViSP's configuration adds -fopenmp, with which Eigen runs its larger products on OpenMP threads
# that spin while they wait: on a loaded machine each product waits for a core. The recogniser's own
# threads are OpenCV's (the nodelet's `threads`); Eigen stays on the calling thread.
add_compile_definitions(EIGEN_DONT_PARALLELIZE)

# The ROS side: nodelet, messages, image transport. Only src/ros, src/nodelets and test/ros see it.
set(NEURODYN_ROS_PACKAGES roscpp roslib nodelet image_transport cv_bridge sensor_msgs geometry_msgs
    std_msgs std_srvs visualization_msgs diagnostic_updater dynamic_reconfigure
    tf2 tf2_ros tf2_geometry_msgs tf2_eigen image_geometry)
find_package(catkin REQUIRED COMPONENTS ${NEURODYN_ROS_PACKAGES} message_generation)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)

add_message_files(FILES Recognition.msg)
# The scene inventory's messages (~objects).
add_message_files(FILES SceneObject.msg SceneObjects.msg)
add_service_files(FILES Learn.srv Forget.srv List.srv SaveLoad.srv Find.srv)
generate_messages(DEPENDENCIES std_msgs sensor_msgs geometry_msgs)
generate_dynamic_reconfigure_options(cfg/Recognizer.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES neurodyn_core neurodyn_ros
  CATKIN_DEPENDS ${NEURODYN_ROS_PACKAGES} message_runtime
  DEPENDS OpenCV
)

# ---------------------------------------------------------------------------
# Layer 1: the ROS-free core (OpenCV, Eigen; yaml-cpp for the parameter file,
# zlib for the memory file's checksum). No ROS header may be included here.
# ---------------------------------------------------------------------------
add_library(neurodyn_core
  src/core/params.cpp
  src/core/features.cpp
  src/core/receptive_field.cpp
  src/core/shape.cpp
  src/core/memory.cpp
  src/core/bank.cpp
  src/core/feedforward.cpp
  src/core/recognizer.cpp
  src/core/visualize.cpp
  src/core/dynamics.cpp
  src/core/refine.cpp
  src/core/manifest.cpp
)
target_include_directories(neurodyn_core PUBLIC include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(neurodyn_core PUBLIC ${OpenCV_LIBS} Eigen3::Eigen PRIVATE yaml-cpp ZLIB::ZLIB)

# ---------------------------------------------------------------------------
# Layer 2: the ROS edge (conversions, parameters, the recogniser on a stream)
# and the nodelets that only wire it up. The core never sees a ROS header.
# ---------------------------------------------------------------------------
add_library(neurodyn_ros
  src/ros/recognizer_ros.cpp
  src/ros/recognition_state.cpp
  src/ros/memory_folder.cpp
  src/ros/table_geometry.cpp
)
target_include_directories(neurodyn_ros PUBLIC include ${catkin_INCLUDE_DIRS}
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
target_link_libraries(neurodyn_ros PUBLIC neurodyn_core ${catkin_LIBRARIES})
add_dependencies(neurodyn_ros ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)

add_library(neurodyn_nodelets SHARED src/nodelets/recognizer_nodelet.cpp)
target_link_libraries(neurodyn_nodelets neurodyn_ros)

add_executable(recognizer_node src/nodelets/recognizer_node.cpp)
target_include_directories(recognizer_node PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(recognizer_node ${catkin_LIBRARIES})

# ---------------------------------------------------------------------------
# Command-line tools (rosrun neurodyn <tool>)
# ---------------------------------------------------------------------------
add_executable(evaluate src/tools/evaluate.cpp)
target_link_libraries(evaluate neurodyn_core)

# coil_manifest: the command line and the protocols' registry, the image helpers, a file per protocol.
add_executable(coil_manifest src/tools/coil_manifest/main.cpp src/tools/coil_manifest/images.cpp
  src/tools/coil_manifest/clean.cpp src/tools/coil_manifest/scenes.cpp src/tools/coil_manifest/pairs.cpp
  src/tools/coil_manifest/scaled.cpp)
target_link_libraries(coil_manifest neurodyn_core)

# Benchmarks (make bench): Google Benchmark from Debian's libbenchmark-dev.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_recognizer bench/bench_recognizer.cpp)
  target_link_libraries(bench_recognizer neurodyn_core benchmark::benchmark)
endif()

# The nodelet's latency, image message to recognition message (make bench-node).
add_executable(bench_node_latency bench/bench_node_latency.cpp)
target_include_directories(bench_node_latency PRIVATE ${catkin_INCLUDE_DIRS}
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
target_link_libraries(bench_node_latency ${catkin_LIBRARIES} ${OpenCV_LIBS})
add_dependencies(bench_node_latency ${PROJECT_NAME}_generate_messages_cpp)


# ===========================================================================
# The simulation (renderer, robot kinematics, synthetic camera nodelet, datasets).
# ===========================================================================
find_package(sensor_msgs REQUIRED)
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)
find_package(assimp REQUIRED)  # mesh files in the catalogue

# Layer 3: the ROS-free OSMesa renderer, scene model, object catalogue and scenarios.
add_library(neurodyn_sim
  src/sim/camera.cpp
  src/sim/mesh.cpp
  src/sim/catalogue.cpp
  src/sim/renderer.cpp
  src/sim/scenario.cpp
  src/sim/mesh_file.cpp
)
target_include_directories(neurodyn_sim PUBLIC include ${OpenCV_INCLUDE_DIRS} PRIVATE ${OSMESA_INCLUDE_DIR})
target_link_libraries(neurodyn_sim PUBLIC ${OpenCV_LIBS} Eigen3::Eigen PRIVATE ${OSMESA_LIBRARY} yaml-cpp assimp::assimp)

# The simulated robot: joints and kinematics from the URDF (urdf + kdl_parser + KDL; no roscore).
find_package(urdf REQUIRED)
find_package(kdl_parser REQUIRED)
find_package(orocos_kdl REQUIRED)
add_library(neurodyn_sim_robot src/sim/robot.cpp)
target_include_directories(neurodyn_sim_robot PUBLIC include
  ${urdf_INCLUDE_DIRS} ${kdl_parser_INCLUDE_DIRS} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(neurodyn_sim_robot PUBLIC neurodyn_sim Eigen3::Eigen
  ${urdf_LIBRARIES} ${kdl_parser_LIBRARIES} ${orocos_kdl_LIBRARIES})

add_executable(render_scene src/tools/render_scene.cpp)
target_link_libraries(render_scene neurodyn_sim neurodyn_sim_robot)
add_executable(render_dataset src/tools/render_dataset.cpp)
target_link_libraries(render_dataset neurodyn_sim neurodyn_sim_robot neurodyn_core)
# make bench-sim: the synthetic camera's frame rate (printed, never asserted).
add_executable(bench_sim bench/bench_sim.cpp)
target_link_libraries(bench_sim neurodyn_sim neurodyn_sim_robot)

# The synthetic camera nodelet (wiring only; the logic is in the two libraries above).
find_package(roscpp REQUIRED)
find_package(roslib REQUIRED)
find_package(nodelet REQUIRED)
find_package(image_transport REQUIRED)
find_package(tf2_ros REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
add_library(neurodyn_sim_nodelets src/nodelets/synthetic_camera.cpp)
target_include_directories(neurodyn_sim_nodelets PRIVATE ${roscpp_INCLUDE_DIRS} ${roslib_INCLUDE_DIRS}
  ${nodelet_INCLUDE_DIRS} ${image_transport_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS}
  ${sensor_msgs_INCLUDE_DIRS} ${std_msgs_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS})
target_link_libraries(neurodyn_sim_nodelets neurodyn_sim neurodyn_sim_robot ${roscpp_LIBRARIES}
  ${roslib_LIBRARIES} ${nodelet_LIBRARIES} ${image_transport_LIBRARIES} ${tf2_ros_LIBRARIES})
install(TARGETS neurodyn_sim neurodyn_sim_robot neurodyn_sim_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS render_scene render_dataset RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES sim_nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# ===========================================================================
# End of the simulation.
# ===========================================================================

install(TARGETS neurodyn_core neurodyn_ros neurodyn_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS evaluate coil_manifest recognizer_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY include/neurodyn/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---------------------------------------------------------------------------
# Tests: gtest units (no roscore) and command-line checks, all through CTest.
# ---------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  set(NEURODYN_COIL_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data/coil-100-31to100"
      CACHE PATH "COIL-100 objects 31-100; tests that need it skip when it is absent")
  catkin_add_gtest(test_core
    test/unit/main.cpp
    test/unit/test_features.cpp
    test/unit/test_receptive_field.cpp
    test/unit/test_shape.cpp
    test/unit/test_memory.cpp
    test/unit/test_params.cpp
    test/unit/test_manifest.cpp
    test/unit/test_feedforward.cpp
    test/unit/test_dynamics.cpp
    test/unit/test_recognizer.cpp
    test/unit/test_refine.cpp
  )
  target_link_libraries(test_core neurodyn_core)
  target_compile_definitions(test_core PRIVATE
    NEURODYN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    NEURODYN_COIL_DIR="${NEURODYN_COIL_DIR}")

  # The ROS edge's ROS-free helpers (linked with the edge library, but no roscore needed).
  catkin_add_gtest(test_edge test/unit/main.cpp test/unit/test_edge.cpp test/unit/test_table_geometry.cpp)
  target_link_libraries(test_edge neurodyn_ros)

  # The nodelet on a live topic (rostest: its own master on a free port; COIL images, skips without them).
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_recognizer_node test/ros/recognizer_node.test test/ros/test_recognizer_node.cpp)
  target_include_directories(test_recognizer_node PRIVATE ${catkin_INCLUDE_DIRS}
    ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
  target_link_libraries(test_recognizer_node ${catkin_LIBRARIES} ${OpenCV_LIBS})
  target_compile_definitions(test_recognizer_node PRIVATE NEURODYN_COIL_DIR="${NEURODYN_COIL_DIR}")
  add_dependencies(test_recognizer_node ${PROJECT_NAME}_generate_messages_cpp)
  add_dependencies(tests neurodyn_nodelets recognizer_node)
  add_rostest(test/ros/recognizer_standalone.test DEPENDENCIES test_recognizer_node)

  # The tools as a user runs them: bad manifests are refused, a small COIL run works.
  add_test(NAME cli_evaluate
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/test_evaluate.sh
            $<TARGET_FILE:evaluate> $<TARGET_FILE:coil_manifest> ${NEURODYN_COIL_DIR})
  add_dependencies(tests evaluate coil_manifest)

  # The simulation's units (renderer against image_geometry, determinism, masks).
  find_package(image_geometry REQUIRED)
  catkin_add_gtest(test_sim
    test/unit/main.cpp
    test/unit/test_sim.cpp
    test/unit/test_sim_robot.cpp
  )
  target_include_directories(test_sim PRIVATE ${image_geometry_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS})
  target_link_libraries(test_sim neurodyn_sim neurodyn_sim_robot ${image_geometry_LIBRARIES})
  target_compile_definitions(test_sim PRIVATE NEURODYN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

  # The simulation's rostest: the nodelet's image, camera_info and tf agree (own master on a free port).
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_sim_camera test/ros/sim_camera.test test/ros/test_sim_camera.cpp)
  target_include_directories(test_sim_camera PRIVATE ${roscpp_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS}
    ${image_geometry_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS})
  target_link_libraries(test_sim_camera ${roscpp_LIBRARIES} ${tf2_ros_LIBRARIES} ${image_geometry_LIBRARIES})
  add_dependencies(tests neurodyn_sim_nodelets)
  add_test(NAME cli_render_dataset
    COMMAND ${CATKIN_DEVEL_PREFIX}/env.sh bash ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/test_render_dataset.sh
            $<TARGET_FILE:render_dataset> $<TARGET_FILE:evaluate>)
  add_dependencies(tests render_dataset evaluate)
endif()

# ===========================================================================
# Servo (ViSP control laws, KDL chains; ROS-free), the GazeController and GraspApproach nodelets,
# their tests.
# ===========================================================================
find_package(VISP REQUIRED COMPONENTS visp_core visp_vs visp_visual_features)
# Layer 2 of the architecture: ViSP and KDL, no ROS header (kdl_parser only parses URDF text).
# cv::KalmanFilter (servo/target_filter.h) is OpenCV's video module.
find_package(OpenCV 4 REQUIRED COMPONENTS core video)
add_library(neurodyn_servo
  src/servo/target_filter.cpp
  src/servo/gating.cpp
  src/servo/kinematics.cpp
  src/servo/gaze_law.cpp
  src/servo/grasp_law.cpp
)
target_include_directories(neurodyn_servo PUBLIC include ${VISP_INCLUDE_DIRS}
  ${kdl_parser_INCLUDE_DIRS} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(neurodyn_servo PUBLIC Eigen3::Eigen opencv_core opencv_video ${VISP_LIBRARIES}
  ${kdl_parser_LIBRARIES} ${orocos_kdl_LIBRARIES})

# The two controllers' nodelets (wiring; the laws and decisions are neurodyn_servo).
add_library(neurodyn_servo_nodelets SHARED
  src/nodelets/gaze_controller.cpp
  src/nodelets/grasp_approach.cpp
)
target_include_directories(neurodyn_servo_nodelets PRIVATE ${urdf_INCLUDE_DIRS})
target_link_libraries(neurodyn_servo_nodelets neurodyn_servo neurodyn_ros ${urdf_LIBRARIES})
add_dependencies(neurodyn_servo_nodelets ${PROJECT_NAME}_generate_messages_cpp)
install(TARGETS neurodyn_servo neurodyn_servo_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES servo_nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# The calibration tool (rosrun neurodyn calibrate): a chessboard on the table, OpenCV's pose, tf2.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_executable(calibrate src/tools/calibrate.cpp)
target_include_directories(calibrate PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(calibrate ${catkin_LIBRARIES} ${OpenCV_LIBS} Eigen3::Eigen)
install(TARGETS calibrate RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# Its result as tf's workspace -> base_link (launch/calibration.launch).

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_servo test/unit/main.cpp test/unit/test_servo.cpp)
  target_link_libraries(test_servo neurodyn_servo neurodyn_sim_robot)
  target_compile_definitions(test_servo PRIVATE NEURODYN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

  # The closed loops on the synthetic camera (rostest: own master on a free port).
  add_rostest_gtest(test_servo_node test/ros/servo_gaze.test test/ros/test_servo_node.cpp)
  target_include_directories(test_servo_node PRIVATE ${catkin_INCLUDE_DIRS}
    ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
  target_link_libraries(test_servo_node ${catkin_LIBRARIES} ${OpenCV_LIBS})
  add_dependencies(test_servo_node ${PROJECT_NAME}_generate_messages_cpp)
  add_dependencies(tests neurodyn_servo_nodelets neurodyn_sim_nodelets neurodyn_nodelets)
  add_rostest(test/ros/servo_grasp.test DEPENDENCIES test_servo_node)
  add_rostest(test/ros/calibration.test DEPENDENCIES test_servo_node calibrate)
  # The grasp approach driven by the recogniser's ~object_pose, against the ground truth's pre-grasp.
  add_rostest_gtest(test_servo_grasp_recognized test/ros/servo_grasp_recognized.test
    test/ros/test_servo_grasp_recognized.cpp)
  target_include_directories(test_servo_grasp_recognized PRIVATE ${catkin_INCLUDE_DIRS}
    ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
  target_link_libraries(test_servo_grasp_recognized ${catkin_LIBRARIES} ${OpenCV_LIBS})
  add_dependencies(test_servo_grasp_recognized ${PROJECT_NAME}_generate_messages_cpp)
  # The calibration file as tf's workspace -> base_link; the simulation's own truth beside it.
  add_rostest_gtest(test_calibration_tf test/ros/calibration_tf.test test/ros/test_calibration_tf.cpp)
  target_include_directories(test_calibration_tf PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_calibration_tf ${catkin_LIBRARIES} ${OpenCV_LIBS} yaml-cpp Eigen3::Eigen)
endif()
# ===========================================================================
# End of servo.
# ===========================================================================

# ===========================================================================
# Reliability (fuzzing, sanitizers, faults).
# ===========================================================================
# The image message check and conversion, ROS-free so that it is fuzzed without a message type.
target_sources(neurodyn_ros PRIVATE src/ros/image_input.cpp)
# The master restarts: re-registers the process with a new master (include/neurodyn/ros/master_watch.h).
target_sources(neurodyn_ros PRIVATE src/ros/master_watch.cpp)

# The renderer calls OpenGL as OSMesa provides it; where another libOpenGL/libGL (GLVND, pulled in
# through OpenCV's viz module when --as-needed is off, as in the sanitizer build) loads before
# OSMesa, every gl* call goes to a dispatcher without a context and the frames stay blank. Linking
# OSMesa into each executable that uses the renderer puts it first in the symbol lookup order.
target_link_libraries(neurodyn_sim INTERFACE ${OSMESA_LIBRARY})

# libFuzzer targets, one per parser of outside data (make fuzz: clang, its own build folder, with
# -fsanitize=fuzzer-no-link,address,undefined on every file; only the fuzz targets link libFuzzer).
option(NEURODYN_FUZZ "build the libFuzzer targets (clang only)" OFF)
if(NEURODYN_FUZZ)
  foreach(t memory manifest params scenario image)
    add_executable(fuzz_${t} test/fuzz/fuzz_${t}.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
  target_link_libraries(fuzz_memory neurodyn_core ZLIB::ZLIB)
  target_link_libraries(fuzz_manifest neurodyn_core)
  target_link_libraries(fuzz_params neurodyn_core)
  target_link_libraries(fuzz_scenario neurodyn_sim)
  target_compile_definitions(fuzz_scenario PRIVATE NEURODYN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_sources(fuzz_image PRIVATE src/ros/image_input.cpp)
  target_link_libraries(fuzz_image neurodyn_core)
  add_custom_target(fuzz_targets DEPENDS fuzz_memory fuzz_manifest fuzz_params fuzz_scenario fuzz_image)
endif()

# Fault tests (make test): a save on a full disk or into a read-only folder keeps the previous file;
# kill -9 at random moments during saves loses no acknowledged view.
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_faults test/unit/main.cpp test/unit/test_memory_faults.cpp)
  target_link_libraries(test_faults neurodyn_core)
  add_executable(memory_writer test/fault/memory_writer.cpp)
  target_link_libraries(memory_writer neurodyn_core)
  add_test(NAME cli_kill_during_save
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/test_kill_during_save.sh $<TARGET_FILE:memory_writer> 30)
  add_dependencies(tests memory_writer)
  # The parsers on what fuzzing found, and the image conversion the node uses (ROS-free).
  catkin_add_gtest(test_fuzz_regressions test/unit/main.cpp test/unit/test_fuzz_regressions.cpp
                   src/ros/image_input.cpp)
  target_link_libraries(test_fuzz_regressions neurodyn_core neurodyn_sim)
  target_compile_definitions(test_fuzz_regressions PRIVATE NEURODYN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  # The master stops and restarts under a running recogniser_node (roscpp, rospy probe: env.sh).
  add_test(NAME cli_master_restart
    COMMAND ${CATKIN_DEVEL_PREFIX}/env.sh bash ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/test_master_restart.sh
            $<TARGET_FILE:recognizer_node> ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/master_restart_probe.py)
  add_dependencies(tests recognizer_node neurodyn_nodelets)
endif()

# make test-sanitize: the whole suite in a build with -fsanitize=address,undefined (NEURODYN_SANITIZE
# marks that build). rostests run ROS's own executables (nodelet manager, python tools), which are not
# instrumented: the ASan runtime is preloaded into them so that our nodelet library can load, and leak
# checking is off there (the python interpreter and ROS's libraries keep memory to exit). Every other
# test (gtests, command-line tests) runs with leak checking on, with test/sanitize/lsan.supp.
option(NEURODYN_SANITIZE "this build is instrumented with ASan and UBSan (make test-sanitize)" OFF)
if(NEURODYN_SANITIZE AND CATKIN_ENABLE_TESTING)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE NEURODYN_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(NEURODYN_UBSAN_OPTIONS "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
  # The environments are set at the end of this file, once every test is registered.
endif()
# ===========================================================================
# End of reliability.
# ===========================================================================

# ===========================================================================
# Evaluation protocols: turn symmetry of objects (angles compared modulo 360/n), used by the manifest
# reader and evaluate. Kept in this one block so that merges touch few lines above.
# ===========================================================================
target_sources(neurodyn_core PRIVATE src/core/symmetry.cpp)
if(CATKIN_ENABLE_TESTING)
  target_sources(test_core PRIVATE test/unit/test_symmetry.cpp)
endif()
# ===========================================================================
# End of the evaluation protocols' block.
# Several computers and an overloaded one (doc/reliability.md). Kept in this one block so that merges
# touch few lines above.
# ===========================================================================
if(CATKIN_ENABLE_TESTING)
  # The recogniser on a core shared with busy processes, fed faster than it answers (~80 s).
  add_test(NAME cli_overload
    COMMAND ${CATKIN_DEVEL_PREFIX}/env.sh bash ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/test_overload.sh
            $<TARGET_FILE:render_scene> ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/overload_probe.py)
  # Two network namespaces joined by a veth pair, the link down for 3 s (~60 s; root, else skipped).
  add_test(NAME cli_two_machines
    COMMAND ${CATKIN_DEVEL_PREFIX}/env.sh bash ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/test_two_machines.sh
            ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/two_machines_probe.py)
  set_tests_properties(cli_overload cli_two_machines PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77)
  # The memory file regression builds its input as fuzz_memory does (header and CRC32 round a payload).
  target_link_libraries(test_fuzz_regressions ZLIB::ZLIB)
  add_dependencies(tests render_scene neurodyn_nodelets neurodyn_sim_nodelets neurodyn_servo_nodelets)
  # Under the sanitizers (make test-sanitize) the nodelet managers are not instrumented and the
  # controllers' real-time bounds cannot hold: both tests say so and are skipped there.
  if(NEURODYN_SANITIZE)
    set_tests_properties(cli_overload cli_two_machines PROPERTIES ENVIRONMENT "NEURODYN_SANITIZED=1")
  endif()
endif()
# ===========================================================================
# End of the several computers block.
# ===========================================================================
# The grasp approach's reach: joint limits, equivalent grasps and their inverse kinematics, the
# table, the second look (servo, ROS-free), and its rostest over many object poses.
# ===========================================================================
target_sources(neurodyn_servo PRIVATE src/servo/grasp_planner.cpp src/servo/approach.cpp)
# The joints' limits and the links' geometry come from the URDF text (liburdf parses; no roscore).
target_include_directories(neurodyn_servo PRIVATE ${urdf_INCLUDE_DIRS})
target_link_libraries(neurodyn_servo PUBLIC ${urdf_LIBRARIES})
if(CATKIN_ENABLE_TESTING)
  add_rostest_gtest(test_servo_grasp_reach test/ros/servo_grasp_reach.test test/ros/test_servo_grasp_reach.cpp)
  target_include_directories(test_servo_grasp_reach PRIVATE ${catkin_INCLUDE_DIRS}
    ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
  target_link_libraries(test_servo_grasp_reach ${catkin_LIBRARIES} ${OpenCV_LIBS} neurodyn_servo)
  add_dependencies(test_servo_grasp_reach ${PROJECT_NAME}_generate_messages_cpp)
endif()
# ===========================================================================

# ===========================================================================
# The table-rectified view and depth (ROS-free geometry, OpenCV and Eigen only): the homography
# from K and the camera's pose over the table, the object's place from a depth image. Linked by the
# ROS edge and the tools; its unit test and benchmark. Kept in this one block for easy merges.
# ===========================================================================
add_library(neurodyn_table_view src/core/table_view.cpp)
target_include_directories(neurodyn_table_view PUBLIC include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(neurodyn_table_view PUBLIC neurodyn_core ${OpenCV_LIBS} Eigen3::Eigen)
target_sources(neurodyn_ros PRIVATE src/ros/table_input.cpp)
target_link_libraries(neurodyn_ros PUBLIC neurodyn_table_view)
target_link_libraries(render_dataset neurodyn_table_view)
add_executable(table_pose_eval src/tools/table_pose_eval.cpp)
target_link_libraries(table_pose_eval neurodyn_table_view neurodyn_core yaml-cpp)
add_executable(bench_table_view bench/bench_table_view.cpp)
target_link_libraries(bench_table_view neurodyn_table_view)
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_table_view test/unit/main.cpp test/unit/test_table_view.cpp)
  target_link_libraries(test_table_view neurodyn_table_view)
endif()
# ===========================================================================

# ===========================================================================
# rviz markers of the recognised object (src/ros/markers.cpp: at the object's metric pose on the
# table, or in the image's frame when there is none), their unit tests and their rostest against
# the simulation's ground truth.
# ===========================================================================
target_sources(neurodyn_ros PRIVATE src/ros/markers.cpp)
if(CATKIN_ENABLE_TESTING)
  target_sources(test_edge PRIVATE test/unit/test_markers.cpp)
  add_rostest_gtest(test_markers_node test/ros/markers.test test/ros/test_markers_node.cpp)
  target_include_directories(test_markers_node PRIVATE ${catkin_INCLUDE_DIRS}
    ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
  target_link_libraries(test_markers_node ${catkin_LIBRARIES} ${OpenCV_LIBS})
  add_dependencies(test_markers_node ${PROJECT_NAME}_generate_messages_cpp)
endif()
# rosrun finds one executable of each tool, the main devel space's, with the sanitizer and fuzz builds
# where the Makefile puts them (stand-ins in a scratch copy of the package; no build needed).
if(CATKIN_ENABLE_TESTING)
  add_test(NAME cli_rosrun_one COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/test_rosrun_one.sh
           ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# ===========================================================================
# The install space (make install PREFIX=DIR): what a robot's workspace uses without the sources.
# The tools find config/ and urdf/ through the package's share folder (neurodyn_package_share:
# rospack, else the install prefix beside the executable), never through the source path.
# ===========================================================================
# RecognizerRos in a file per job (set-up and parameters; image input and stepping; services;
# publishing); the servo nodelets' parameter blocks read in one place.
target_sources(neurodyn_ros PRIVATE src/ros/recognizer_ros_input.cpp src/ros/recognizer_ros_services.cpp
  src/ros/recognizer_ros_publish.cpp)
target_sources(neurodyn_servo_nodelets PRIVATE src/ros/servo_params.cpp)
add_library(neurodyn_package_share STATIC src/ros/package_share.cpp)
set_target_properties(neurodyn_package_share PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(neurodyn_package_share PUBLIC include PRIVATE ${roslib_INCLUDE_DIRS})
target_link_libraries(neurodyn_package_share PRIVATE ${roslib_LIBRARIES})
foreach(tool render_scene render_dataset table_pose_eval bench_sim)
  target_link_libraries(${tool} neurodyn_package_share)
endforeach()
install(TARGETS neurodyn_table_view
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS table_pose_eval RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# calibration.launch runs publish_calibration.py; pose_while_moving.py reads a demo's bag. Their first
# line names Debian's python3 (a python3 earlier on PATH may lack rospy). The destination is absolute
# so that catkin makes no devel-space relay: in the devel space rosrun finds them in scripts/, and a
# relay beside them would make it ask which one to run.
catkin_install_python(PROGRAMS scripts/publish_calibration.py scripts/pose_while_moving.py
  DESTINATION ${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  # Installs into a scratch prefix (DESTDIR), then with the sources, build and devel folders hidden
  # (a mount namespace, empty tmpfs over each; root, else skipped) and only the install's
  # setup.bash sourced: the launch files and tools run (~2 min).
  add_test(NAME cli_install
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/cli/test_install.sh
            ${CMAKE_BINARY_DIR} ${CATKIN_DEVEL_PREFIX} ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(cli_install PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77)
  # Under the sanitizers the installed nodelets would need ASan preloaded into ROS's own executables,
  # and the leak checker's suppressions lie in the hidden source tree: the test says so and is skipped.
  if(NEURODYN_SANITIZE)
    set_tests_properties(cli_install PROPERTIES ENVIRONMENT "NEURODYN_SANITIZED=1")
  endif()
  add_dependencies(tests neurodyn_nodelets neurodyn_sim_nodelets neurodyn_servo_nodelets recognizer_node
    evaluate render_dataset calibrate table_pose_eval)
endif()
# ===========================================================================
# End of the install space.
# ===========================================================================

# ---------------------------------------------------------------------------
# The scene inventory: sequential attention with inhibition of return (core),
# its messages, and its unit tests.
# ---------------------------------------------------------------------------
target_sources(neurodyn_core PRIVATE src/core/scene.cpp)
# RecognizerRos's scene wiring (~scene: ~objects, its markers and tf frames, ~find among them).
target_sources(neurodyn_ros PRIVATE src/ros/recognizer_ros_scene.cpp)
# coil_manifest --protocol scene: four objects apart on a texture.
target_sources(coil_manifest PRIVATE src/tools/coil_manifest/inventory.cpp)
# What the revisits cost per frame at 1, 5 and 10 objects (figures printed, never asserted).
add_executable(bench_scene bench/bench_scene.cpp)
target_link_libraries(bench_scene neurodyn_core)
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_scene test/unit/main.cpp test/unit/test_scene.cpp)
  target_link_libraries(test_scene neurodyn_core)
  target_compile_definitions(test_scene PRIVATE NEURODYN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  # On the simulation: every object listed on its ground truth, the book taken away and put back, the
  # mug pushed.
  add_rostest_gtest(test_scene_node test/ros/scene.test test/ros/test_scene.cpp)
  target_include_directories(test_scene_node PRIVATE ${catkin_INCLUDE_DIRS}
    ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
  target_link_libraries(test_scene_node ${catkin_LIBRARIES} ${OpenCV_LIBS})
  add_dependencies(test_scene_node ${PROJECT_NAME}_generate_messages_cpp)
endif()

# make test-sanitize: every test's environment (see the reliability block), set here, after the last
# test is registered. A test that sets an environment of its own keeps it.
if(NEURODYN_SANITIZE AND CATKIN_ENABLE_TESTING)
  get_property(neurodyn_tests DIRECTORY PROPERTY TESTS)
  foreach(t ${neurodyn_tests})
    get_test_property(${t} ENVIRONMENT neurodyn_own_env)
    if(neurodyn_own_env)
      continue()
    endif()
    if(t MATCHES "rostest")
      # The scene rostest follows a pushed mug on the simulation's wall clock; at the instrumented
      # build's speed the recogniser sees too few frames of the push to track the mug, and its entry
      # is lost. There the simulation runs in slow motion (test/ros/scene.test, ~time_scale).
      set(neurodyn_sim_scale "")
      if(t MATCHES "test_ros_scene")
        set(neurodyn_sim_scale ";NEURODYN_SIM_TIME_SCALE=0.5")
      endif()
      set_tests_properties(${t} PROPERTIES ENVIRONMENT
        "LD_PRELOAD=${NEURODYN_LIBASAN};ASAN_OPTIONS=halt_on_error=1:detect_leaks=0;${NEURODYN_UBSAN_OPTIONS}${neurodyn_sim_scale}")
    else()
      set_tests_properties(${t} PROPERTIES ENVIRONMENT
        "ASAN_OPTIONS=halt_on_error=1:detect_leaks=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/test/sanitize/lsan.supp:print_suppressions=0;${NEURODYN_UBSAN_OPTIONS}")
    endif()
  endforeach()
endif()
