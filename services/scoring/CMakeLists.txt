# The pure scoring core: metrics, evaluation, leaderboard ranking, the model
# and its access policy.
gtb_library(gtb_scoring_core
  SOURCES coverage.cc error_stats.cc evaluate.cc kitti_odometry.cc
          leaderboard.cc metric_json.cc metrics.cc model.cc policy.cc
          rpe_pairs.cc score_interval.cc
  DEPS gtb_trajectory gtb_geometry gtb_lie gtb_text gtb_auth gtb_strings gtb_base
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# Stores and workers: what the server runs the core with.
gtb_library(gtb_scoring_store
  SOURCES scoring_store.cc scoring_store_submissions.cc scoring_store_jobs.cc
          score_submission.cc worker_pool.cc change_feed.cc
  DEPS gtb_scoring_core gtb_storage gtb_sql gtb_auth
  PRIVATE_DEPS nlohmann_json::nlohmann_json spdlog::spdlog)

# The gRPC adapter.
gtb_library(gtb_scoring_grpc
  SOURCES scoring_proto.cc scoring_service.cc scoring_service_submissions.cc
  DEPS gtb_scoring_store gtb_auth_grpc gtb_protos gtb_server_common gRPC::grpc++)
