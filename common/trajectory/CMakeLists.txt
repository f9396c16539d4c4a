gtb_library(gtb_trajectory
  SOURCES align.cc associate.cc euroc_format.cc formats.cc
          fresh_memory.cc kitti_format.cc packed.cc pose_checks.cc pose_covariances.cc pose_sink.cc
          stream_parser.cc tum_format.cc
  DEPS gtb_text gtb_geometry gtb_strings gtb_base Eigen3::Eigen)
