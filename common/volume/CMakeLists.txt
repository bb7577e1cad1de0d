# Volumes: the formats and their loading, patient space, the checks every
# loader applies, and the bricks a dataset is cut into.
add_library(vrc_volume STATIC
  bricks.cpp
  dicom.cpp
  dicom_file.cpp
  dicom_slice.cpp
  intensity_stats.cpp
  metaimage.cpp
  nifti.cpp
  nrrd.cpp
  patient_space.cpp
  raw_volume.cpp
  synthetic_volumes.cpp
  text_header.cpp
  volume.cpp
  volume_checks.cpp
  volume_file.cpp
  volume_formats.cpp
  volume_io.cpp
  zlib_stream.cpp
)
target_link_libraries(vrc_volume PUBLIC vrc_system glm::glm PRIVATE ZLIB::ZLIB gdcmMSFF)
# DICOM: GDCM's parser and codecs (dicom_file.cpp alone includes them).
target_include_directories(vrc_volume PRIVATE ${GDCM_INCLUDE_DIRS})
# The passes over every voxel of a dataset, whose min/max and counting loops
# -O3 vectorises (see render/): the bricks' block ranges, the value range and
# the intensity histogram (of a 1.8 GB CT, the value range took 0.9 s at -O2).
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT VRC_FUZZ)
  set_source_files_properties(bricks.cpp volume.cpp intensity_stats.cpp PROPERTIES COMPILE_OPTIONS -O3)
endif()
