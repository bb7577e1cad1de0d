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
# The bricks' block ranges, whose min/max passes -O3 vectorises (see render/).
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT VRC_FUZZ)
  set_source_files_properties(bricks.cpp PROPERTIES COMPILE_OPTIONS -O3)
endif()
