#include "common/trajectory/pose_covariances.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>

#include <Eigen/Eigenvalues>

#include "common/strings/str_cat.h"
#include "common/text/text_fields.h"
#include "common/trajectory/raw_bytes.h"

namespace gtbench {
namespace {

constexpr char kMagic[4] = {'G', 'T', 'B', 'C'};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = 4 + 4 + 4 + 8;
constexpr size_t kMaxDim = 6;

std::string Entry(int dim, int k) { return StrCat("c", k / dim + 1, k % dim + 1); }

std::string NumberText(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return text::FormatDouble(v);
}

// Why one row-major block is not a covariance, or nothing.
std::optional<std::string> BlockProblem(const double* c, int dim) {
  double largest = 0;
  for (int k = 0; k < dim * dim; ++k) {
    if (!std::isfinite(c[k])) return StrCat(Entry(dim, k), " is ", NumberText(c[k]), ", not finite");
    largest = std::max(largest, std::abs(c[k]));
  }
  for (int r = 0; r < dim; ++r) {
    for (int col = r + 1; col < dim; ++col) {
      const double a = c[r * dim + col], b = c[col * dim + r];
      if (std::abs(a - b) > kCovarianceSymmetryTolerance * largest) {
        return StrCat("not symmetric: ", Entry(dim, r * dim + col), " = ", NumberText(a), " but ",
                      Entry(dim, col * dim + r), " = ", NumberText(b));
      }
    }
  }
  if (largest == 0) return std::nullopt;  // a zero block: an exact pose
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(dim, dim);
  std::memcpy(m.data(), c, sizeof(double) * dim * dim);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(m, Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success) return std::string("eigenvalues did not converge");
  const Eigen::VectorXd& eigen = solver.eigenvalues();  // ascending
  const double scale = std::max(std::abs(eigen(0)), std::abs(eigen(dim - 1)));
  if (eigen(0) < -kCovariancePsdTolerance * scale) {
    return StrCat("not positive semi-definite: smallest eigenvalue ", NumberText(eigen(0)));
  }
  return std::nullopt;
}

using internal::AppendRaw;
using internal::LoadRaw;

// from_chars takes "nan" and "inf" too, so the message can say which.
bool ParseNumber(std::string_view field, double* value) {
  const char* begin = text::SkipPlus(field.data(), field.data() + field.size());
  const char* end = field.data() + field.size();
  const auto [next, ec] = std::from_chars(begin, end, *value);
  return ec == std::errc() && next == end && begin != end;
}

}  // namespace

absl::Status ValidatePoseCovariances(const PoseCovariances& covariances, size_t gt_poses) {
  const int dim = covariances.dim;
  if (dim == 0) {
    if (!covariances.values.empty()) {
      return absl::InvalidArgumentError("covariances: dim 0 (none) with values given");
    }
    return absl::OkStatus();
  }
  if (dim != 3 && dim != 6) {
    return absl::InvalidArgumentError(
        StrCat("covariances: dim is ", dim, "; expected 3 (planar x, y, theta) or 6 (SE(3))"));
  }
  const size_t block = static_cast<size_t>(dim * dim);
  if (covariances.values.size() % block != 0) {
    return absl::InvalidArgumentError(StrCat("covariances: ", covariances.values.size(),
                                             " values are not whole ", dim, "x", dim, " blocks"));
  }
  if (covariances.poses() != gt_poses) {
    return absl::InvalidArgumentError(StrCat("covariances: ", covariances.poses(),
                                             " blocks for a ground truth of ", gt_poses, " poses"));
  }
  for (size_t i = 0; i < gt_poses; ++i) {
    if (auto problem = BlockProblem(covariances.values.data() + i * block, dim)) {
      return absl::InvalidArgumentError(StrCat("covariance of pose ", i, ": ", *problem));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<PoseCovariances> ParseCovarianceCsv(std::string_view content,
                                                   std::string_view source_name,
                                                   const Trajectory& gt) {
  text::LineReader lines(content);
  std::string_view line;
  if (!lines.Next(&line)) {
    return absl::InvalidArgumentError(StrCat(source_name, ": empty; expected a header t,c11,..."));
  }
  PoseCovariances out;
  std::array<std::string_view, 1 + kMaxDim * kMaxDim + 1> fields;
  const size_t header_fields = text::SplitCommas(line, fields);
  for (int dim : {3, 6}) {
    if (header_fields != static_cast<size_t>(1 + dim * dim) || fields[0] != "t") continue;
    bool named = true;
    for (int k = 0; k < dim * dim && named; ++k) named = fields[1 + k] == Entry(dim, k);
    if (named) out.dim = dim;
  }
  const text::SourceLine header_at{source_name, lines.line_number()};
  if (out.dim == 0) {
    return text::LineError(header_at, StrCat("header ", text::QuoteToken(line),
                                             " is not t,c11,...,c33 (planar) or t,c11,...,c66"));
  }
  const int dim = out.dim;
  const size_t block = static_cast<size_t>(dim * dim);
  out.values.reserve(gt.size() * block);
  size_t row = 0;
  while (lines.Next(&line)) {
    const text::SourceLine at{source_name, lines.line_number()};
    if (line.empty()) continue;  // a trailing newline or blank separators
    const size_t count = text::SplitCommas(line, fields);
    if (count != 1 + block) {
      return text::LineError(at, StrCat("expected ", 1 + block, " columns, found ", count));
    }
    int64_t stamp_ns = 0;
    const auto [next, ec] = std::from_chars(fields[0].data(), fields[0].data() + fields[0].size(),
                                            stamp_ns);
    if (ec != std::errc() || next != fields[0].data() + fields[0].size() || fields[0].empty()) {
      return text::LineError(at, StrCat("t ", text::QuoteToken(fields[0]),
                                        " is not an integer nanosecond stamp"));
    }
    if (row >= gt.size()) {
      return text::LineError(at, StrCat("more rows than the ", gt.size(),
                                        " poses of the ground truth"));
    }
    if (gt.has_stamps() && stamp_ns != gt.stamps_ns[row]) {
      return text::LineError(at, StrCat("t = ", stamp_ns, " but ground-truth pose ", row,
                                        " is at ", gt.stamps_ns[row], " ns"));
    }
    for (size_t k = 0; k < block; ++k) {
      double value = 0;
      if (!ParseNumber(fields[1 + k], &value)) {
        return text::LineError(at, StrCat(Entry(dim, static_cast<int>(k)), " ",
                                          text::QuoteToken(fields[1 + k]), " is not a number"));
      }
      out.values.push_back(value);
    }
    if (auto problem = BlockProblem(out.values.data() + row * block, dim)) {
      return text::LineError(at, StrCat("pose ", row, ": ", *problem));
    }
    ++row;
  }
  if (row != gt.size()) {
    return absl::InvalidArgumentError(StrCat(source_name, ": ", row, " rows for a ground truth of ",
                                             gt.size(), " poses"));
  }
  return out;
}

std::string FormatCovarianceCsv(const std::vector<int64_t>& stamps_ns,
                                const PoseCovariances& covariances) {
  const int dim = covariances.dim;
  std::string out = "t";
  for (int k = 0; k < dim * dim; ++k) StrAppend(&out, ",", Entry(dim, k));
  out += '\n';
  const size_t block = static_cast<size_t>(dim * dim);
  for (size_t i = 0; i < covariances.poses(); ++i) {
    StrAppend(&out, i < stamps_ns.size() ? stamps_ns[i] : static_cast<int64_t>(i));
    for (size_t k = 0; k < block; ++k) {
      out += ',';
      text::AppendDouble(covariances.values[i * block + k], &out);
    }
    out += '\n';
  }
  return out;
}

std::string PackPoseCovariances(const PoseCovariances& covariances) {
  const uint64_t n = covariances.poses();
  std::string out;
  out.reserve(kHeaderBytes + covariances.values.size() * 8);
  out.append(kMagic, 4);
  AppendRaw(&out, kVersion);
  AppendRaw(&out, static_cast<uint32_t>(covariances.dim));
  AppendRaw(&out, n);
  out.append(reinterpret_cast<const char*>(covariances.values.data()),
             covariances.values.size() * sizeof(double));
  return out;
}

absl::StatusOr<PoseCovariances> UnpackPoseCovariances(std::string_view bytes) {
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, 4) != 0) {
    return absl::DataLossError("packed covariances: bad header");
  }
  const auto version = LoadRaw<uint32_t>(bytes.data() + 4);
  if (version != kVersion) {
    return absl::DataLossError(StrCat("packed covariances: unknown version ", version));
  }
  const auto dim = LoadRaw<uint32_t>(bytes.data() + 8);
  const auto n = LoadRaw<uint64_t>(bytes.data() + 12);
  if (dim != 3 && dim != 6) {
    return absl::DataLossError(StrCat("packed covariances: dim ", dim));
  }
  const uint64_t block_bytes = uint64_t{dim} * dim * sizeof(double);
  if (n > (bytes.size() - kHeaderBytes) / block_bytes ||
      bytes.size() - kHeaderBytes != n * block_bytes) {
    return absl::DataLossError(StrCat("packed covariances: ", bytes.size(), " bytes for ", n,
                                      " blocks of ", dim, "x", dim));
  }
  PoseCovariances out;
  out.dim = static_cast<int>(dim);
  out.values.resize(n * dim * dim);
  std::memcpy(out.values.data(), bytes.data() + kHeaderBytes, n * block_bytes);
  return out;
}

}  // namespace gtbench
