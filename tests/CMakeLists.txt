# One doctest binary per area; ctest runs each as one test.
add_library(vrc_test_main STATIC support/test_main.cpp)
target_link_libraries(vrc_test_main PUBLIC doctest::doctest vrc_image vrc_image_read)

function(vrc_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE vrc_test_main)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "VRC_SOURCE_DIR=${PROJECT_SOURCE_DIR};VRC_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endfunction()

vrc_test(test_volume_io unit/test_volume_io.cpp unit/test_volume_files.cpp unit/test_patient_space.cpp unit/test_dicom.cpp)
# volume_files.h writes gzip and zlib test files.
target_link_libraries(test_volume_io PRIVATE ZLIB::ZLIB)
vrc_test(test_render unit/test_render_analytic.cpp unit/test_render_determinism.cpp unit/test_cell_masks.cpp unit/test_clear_reach.cpp
         unit/test_cpu_variant.cpp unit/test_cell_reuse.cpp unit/test_ray_footprint.cpp)
vrc_test(test_camera unit/test_camera.cpp)
vrc_test(test_accuracy unit/test_preintegration.cpp unit/test_reference_render.cpp unit/test_preintegrated_render.cpp
         unit/test_accuracy_report.cpp)
target_link_libraries(test_accuracy PRIVATE vrc_accuracy)
vrc_test(test_transfer_function unit/test_transfer_function.cpp unit/test_det_math.cpp)
vrc_test(test_cluster_sim sim/test_cluster_sim.cpp sim/test_cluster_failures.cpp sim/test_slave_mechanisms.cpp
         unit/test_pixel_results.cpp sim/test_dealt_bricks.cpp)
target_link_libraries(test_cluster_sim PRIVATE vrc_master_core vrc_slave_core vrc_orbit_client)
# Peers that lie, and the chaos soak, in the simulated cluster.
vrc_test(test_trust sim/test_lying_peers.cpp)
target_link_libraries(test_trust PRIVATE vrc_master_core vrc_slave_core vrc_orbit_client)
vrc_test(test_units unit/test_partition.cpp unit/test_codec.cpp unit/test_stats_json.cpp unit/test_frame_assembly.cpp unit/test_brick_holdings.cpp unit/test_job_summary.cpp
         unit/test_command_line.cpp unit/test_progress_line.cpp unit/test_config.cpp
         unit/test_bricks.cpp unit/test_frame_files.cpp
         unit/test_load_worker.cpp unit/test_isolated_call.cpp ${PROJECT_SOURCE_DIR}/master/load_worker.cpp
         unit/test_orbit_client.cpp unit/test_orbit_page.cpp
         ${PROJECT_SOURCE_DIR}/client/frame_files.cpp ${PROJECT_SOURCE_DIR}/client/ownership_image.cpp
         ${PROJECT_SOURCE_DIR}/client/orbit_page.cpp ${PROJECT_SOURCE_DIR}/client/orbit_report.cpp)
target_link_libraries(test_units PRIVATE vrc_master_core vrc_orbit_client vrc_transport)
# Videos through the FFmpeg module, decoded back with FFmpeg.
vrc_test(test_video unit/test_video.cpp support/video_read.cpp)
target_link_libraries(test_video PRIVATE PkgConfig::LIBAV)
add_dependencies(test_video vrc_video)
# Its own binary: the heap must be fresh, as a daemon's is when main() tunes it.
vrc_test(test_heap unit/test_heap_tuning.cpp)
vrc_test(test_curve unit/test_curve_keys.cpp unit/test_zap.cpp)
target_link_libraries(test_curve PRIVATE vrc_transport)
# Extreme cases and stability against analytic answers; what a frame leaves out.
vrc_test(test_extreme unit/test_stability.cpp unit/test_extreme_camera.cpp unit/test_extreme_volumes.cpp sim/test_extreme_images.cpp
         sim/test_leave_out.cpp)
target_link_libraries(test_extreme PRIVATE vrc_master_core vrc_slave_core vrc_orbit_client ZLIB::ZLIB)
# Alone in their processes, so that the peak memory is the big image's, or the big volume's bricking.
vrc_test(test_extreme_large_image unit/test_extreme_large_image.cpp)
vrc_test(test_extreme_large_volume unit/test_extreme_large_volume.cpp)
# Hostile and broken input: every check of invariant 4, the limits, the data root.
vrc_test(test_hostile unit/test_hostile_input.cpp sim/test_hostile_master.cpp sim/test_hostile_slave.cpp)
target_link_libraries(test_hostile PRIVATE vrc_master_core vrc_slave_core vrc_transport ZLIB::ZLIB)

# The command line: one clear line and a non-zero exit for bad input.
function(vrc_cli_test name regex)
  add_test(NAME ${name} COMMAND vrc ${ARGN})
  # Run in the build tree, so a test that renders after all leaves nothing in the checkout.
  set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}" WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()
vrc_cli_test(cli_missing_volume "vrc: error: /nonexistent.nrrd: cannot open" render /nonexistent.nrrd)
vrc_cli_test(cli_bad_size "--size: '0x5' is not WxH" render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --size 0x5)
vrc_cli_test(cli_unknown_tf "no such transfer-function file or preset" render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --tf nosuch)
vrc_cli_test(cli_partial_camera "needs all of --eye, --center and --up" render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --eye 1,2,3)
vrc_cli_test(cli_unwritable_output "does not exist" render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --out /nonexistent/x.png)
# DICOM: a DICOMDIR of several series lists them; --series picks one (pydicom's test files).
vrc_cli_test(cli_dicom_series_listed "holds 13 series; pick one with --series UID: .*CT, 5 slices"
             render ${PROJECT_SOURCE_DIR}/data/pydicom/dicomdirtests/DICOMDIR --size 16x16)
vrc_cli_test(cli_dicom_series_picked "wrote .*ct5n.png"
             render ${PROJECT_SOURCE_DIR}/data/pydicom/dicomdirtests/DICOMDIR --size 16x16 --series
             1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.6 --out ct5n.png)
# Out-of-range values name their flag (255,255,255 is not a colour here).
vrc_cli_test(cli_colour_range "--background: '255,255,255': each of R,G,B must lie within 0 to 1"
             render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --background 255,255,255)
vrc_cli_test(cli_coefficient_range "--specular: Value -1 not in range 0" render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --specular -1)
vrc_cli_test(cli_elevation_range "--elevation: Value 100 not in range -90" orbit x.nrrd --elevation 100)
# --version: the release and the protocol, from the client and both daemons.
vrc_cli_test(cli_step_needs_orbit "--step-deg requires --frames" render x.nrrd --step-deg 10)
vrc_cli_test(cli_help_exit_codes "Exit codes: 0 done; 1 an error" --help)
vrc_cli_test(cli_version "^vrc [0-9]+[.][0-9]+[.][0-9]+ [(]protocol [0-9]+[)]" --version)
foreach(daemon vrc-master vrc-slave)
  add_test(NAME cli_version_${daemon} COMMAND ${daemon} --version)
  set_tests_properties(cli_version_${daemon} PROPERTIES PASS_REGULAR_EXPRESSION "^${daemon} [0-9]+[.][0-9]+[.][0-9]+ [(]protocol [0-9]+[)]")
endforeach()
vrc_cli_test(cli_help "Sample step in mm" render --help)
# A transfer function that hides the whole volume is said, with the volume's values (the MRI's 0..255).
vrc_cli_test(cli_invisible_volume "leaves 32 of the volume's 32 bricks transparent \\(all of them.*values run from 0 to 255"
             render ${PROJECT_SOURCE_DIR}/data/mri/KmeansTest_T1UCharRaw.nii.gz --tf ${CMAKE_CURRENT_SOURCE_DIR}/support/tf-opaque-above-5000.json
             --size 8x8 --out invisible.png)
# With no --tf the volume's values choose: the MRI gets mri-brain over its percentiles.
vrc_cli_test(cli_auto_tf "transfer function mri-brain over [0-9.]+ to [0-9.]+, the 1st to 99th percentile"
             render ${PROJECT_SOURCE_DIR}/data/mri/KmeansTest_T1UCharRaw.nii.gz --size 8x8 --out auto.png)
vrc_cli_test(cli_bad_window "--window: a window needs a positive, finite width" render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --window -5)
vrc_cli_test(cli_view_and_azimuth "--azimuth excludes --view" render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --view left --azimuth 3)
# A local cluster may have as many slaves as a frame (no longer 255), and no more.
vrc_cli_test(cli_local_slaves "--local: Value 9000 not in range 1 to 8192" orbit x.nrrd --local 9000)
vrc_cli_test(cli_output_format "x.tif: vrc writes .png \\(8-bit RGB\\) or .exr \\(float RGBA\\) images, not '.tif'"
             render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --size 8x8 --out x.tif)
vrc_cli_test(cli_weights_format "w.jpg: this image is written as PNG: name it .png"
             render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --size 8x8 --out x.png --weights w.jpg)
vrc_cli_test(cli_preintegrate_mip "--preintegrate: pre-integration applies to composite blending only"
             render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --blend mip --preintegrate)
vrc_cli_test(cli_bench_accuracy_mip "blends by mip: the bench measures composite rendering only"
             bench accuracy ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --tf mip-grey)
# The blend modes come from one table: the parser lists every row.
vrc_cli_test(cli_blend_unknown "--blend: .*composite.*mip.*minip.*average" render x.nrrd --blend sum)
vrc_cli_test(cli_tf_blend_unknown "\"blend\" must be composite, mip, minip or average, not \"sum\""
             render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --tf ${CMAKE_CURRENT_SOURCE_DIR}/support/tf-blend-sum.json)
vrc_cli_test(cli_bench_accuracy_help "the Pareto front is taken on CPU time" bench accuracy --help)
vrc_cli_test(cli_help_lists_keygen "keygen +Make a CURVE key pair" --help)
vrc_cli_test(cli_keygen_help "NAME: writes NAME.key and NAME.pub" keygen --help)
vrc_cli_test(cli_keygen_unwritable "vrc: error: cannot create /nonexistent/k.key" keygen --out /nonexistent/k)
# EXR goes through the OpenImageIO module: without it, one line saying where it was looked for.
vrc_cli_test(cli_exr_module_missing "EXR output needs vrc's OpenImageIO module libvrc_exr.so, not found \\(looked at /nonexistent/libvrc_exr.so\\)"
             render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --size 8x8 --out missing_module.exr)
set_tests_properties(cli_exr_module_missing PROPERTIES ENVIRONMENT "VRC_EXR_MODULE=/nonexistent/libvrc_exr.so")
# --video without FFmpeg's module: one line saying where it was looked for, before any work.
vrc_cli_test(cli_video_module_missing "--video: Video output needs vrc's FFmpeg module libvrc_video.so, not found \\(looked at /nonexistent/libvrc_video.so\\)"
             orbit ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --size 8x8 --local 1 --frames 1 --video v.mp4 --out orbit_missing_video)
set_tests_properties(cli_video_module_missing PROPERTIES ENVIRONMENT "VRC_VIDEO_MODULE=/nonexistent/libvrc_video.so")
vrc_cli_test(cli_video_odd_size "--video: v.mp4: H.264 and VP9 need an even width and height, not 9x8"
             render ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --size 9x8 --frames 2 --video v.mp4)
# vrc orbit --exr fails before it starts a cluster, not at the first frame.
vrc_cli_test(cli_orbit_exr_module_missing "vrc: error: EXR output needs vrc's OpenImageIO module libvrc_exr.so, not found"
             orbit ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr --size 8x8 --local 1 --frames 1 --exr --out orbit_missing_module)
set_tests_properties(cli_orbit_exr_module_missing PROPERTIES ENVIRONMENT "VRC_EXR_MODULE=/nonexistent/libvrc_exr.so")
# A misspelt flag or subcommand: the nearest one, in all three programs.
vrc_cli_test(cli_suggest_flag "vrc: did you mean --elevation[?]" render x.nrrd --elevaton 3 --out x.png)
vrc_cli_test(cli_suggest_with_required "vrc: did you mean --azimuths[?]" orbit x.nrrd --aziumths 1,2)
vrc_cli_test(cli_suggest_subcommand "vrc: did you mean orbit[?]" orbt)
add_test(NAME cli_suggest_master COMMAND vrc-master --confg x.toml)
set_tests_properties(cli_suggest_master PROPERTIES PASS_REGULAR_EXPRESSION "vrc-master: did you mean --config[?]")
add_test(NAME cli_suggest_slave COMMAND vrc-slave --nmae s1)
set_tests_properties(cli_suggest_slave PROPERTIES PASS_REGULAR_EXPRESSION "vrc-slave: did you mean --name[?]")
vrc_cli_test(cli_orbit_key_needs_master_key "--key requires --master-key" orbit x.nrrd --frames 1 --out o --master tcp://127.0.0.1:1 --key k.key)
# Real daemons on loopback ports, driven through the real `vrc` binary.
function(vrc_integration_test name timeout_s)
  # The ownership images' colours: integration_orbit.h reads them back.
  vrc_test(${name} ${ARGN} ${PROJECT_SOURCE_DIR}/client/ownership_image.cpp)
  target_compile_definitions(${name} PRIVATE VRC_BIN="$<TARGET_FILE:vrc>"
                             VRC_MASTER_BIN="$<TARGET_FILE:vrc-master>" VRC_SLAVE_BIN="$<TARGET_FILE:vrc-slave>")
  add_dependencies(${name} vrc vrc-master vrc-slave)
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout_s})
endfunction()
vrc_integration_test(test_integration 300 live/test_integration.cpp)
# The same with CURVE on: listed keys render, unknown ones get nothing.
vrc_integration_test(test_integration_curve 120 live/test_integration_curve.cpp)
target_link_libraries(test_integration_curve PRIVATE vrc_transport)
vrc_integration_test(test_extreme_cli 120 live/test_extreme_cli.cpp)
# Thousands of hostile frames to live daemons, then an orbit.
vrc_integration_test(test_flood 180 live/test_flood.cpp)
target_link_libraries(test_flood PRIVATE vrc_transport)
# Lying peers and memory floods against live daemons.
vrc_integration_test(test_live_attacks 240 live/test_live_attacks.cpp)
target_link_libraries(test_live_attacks PRIVATE vrc_transport vrc_master_core)
# vrc orbit --video and vrc render --video against the PNGs they wrote.
vrc_integration_test(test_video_cli 180 live/test_video_cli.cpp support/video_read.cpp)
target_link_libraries(test_video_cli PRIVATE PkgConfig::LIBAV)
add_dependencies(test_video_cli vrc_video)
# report.html of a real orbit in headless Chromium (skipped, saying why, without it).
vrc_integration_test(test_report_browser 180 live/test_report_browser.cpp)
# Failures with real daemons on loopback: kills, pauses, restarts, joins, cancels.
vrc_integration_test(test_failures 300 live/test_failures.cpp)
# Hosts with their own addresses in network namespaces, links shaped with tc:
# root only; exits 77 (skipped, with the reason printed) where namespaces cannot be made.
add_test(NAME netns_cluster COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/live/netns_cluster.py ${PROJECT_SOURCE_DIR}
         ${PROJECT_BINARY_DIR})
set_tests_properties(netns_cluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
# The compose cluster started for real, on a private engine where none answers; skipped (77) where none can run.
# Its image build takes both cores for minutes: PROCESSORS 2 keeps the timing-sensitive tests from running beside it.
add_test(NAME docker_cluster COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/live/docker_cluster.py ${PROJECT_SOURCE_DIR}
         ${PROJECT_BINARY_DIR})
set_tests_properties(docker_cluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1800 PROCESSORS 2)
# docker-compose.yml, the Dockerfile, configs/compose.toml and configs/vrc-slave.service agree (no Docker engine here).
# Debian's interpreter, which python3-yaml installs for: another python3 (pyenv, venv) may come first on PATH.
add_test(NAME deployment_files COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/live/check_deployment.py ${PROJECT_SOURCE_DIR}
         ${PROJECT_BINARY_DIR} $<TARGET_FILE:vrc-master> $<TARGET_FILE:vrc-slave> $<TARGET_FILE:vrc>)
# The install rules' layout, and the installed vrc finding its EXR module in it.
add_test(NAME install_layout COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live/check_install.sh ${PROJECT_BINARY_DIR}
         ${PROJECT_SOURCE_DIR}/data/cranium/cranium.nhdr)
set_tests_properties(install_layout PROPERTIES PASS_REGULAR_EXPRESSION "check_install: installed and ran from")
# The folders' layering: common/system <- volume <- render <- image, config, proto, net (docs/design.md).
add_test(NAME layering COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/unit/check_layering.py ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES PASS_REGULAR_EXPRESSION "every include below its own")
# The sources as .clang-format has them.
add_test(NAME format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/unit/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(format PROPERTIES PASS_REGULAR_EXPRESSION "files as .clang-format has them")
