#include "synthetic_stream.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "divnav/core/hash_uniform.hpp"

namespace divnav::cli {

void fillSyntheticQuerySet(const SyntheticStreamShape& shape, dataflow::QuerySetMsg& out) {
  const int dim = shape.feature_dim;
  out.query_id = 1;
  out.texts.assign(static_cast<std::size_t>(shape.queries), "thing");
  out.embedding_dim = dim;
  out.embeddings.resize(static_cast<std::size_t>(shape.queries) * dim);
  for (int q = 0; q < shape.queries; ++q) {
    double n2 = 0;
    for (int k = 0; k < dim; ++k) {
      const float v = hashUniform(7000 + q * dim + k);
      out.embeddings[q * dim + k] = v;
      n2 += v * v;
    }
    for (int k = 0; k < dim; ++k) out.embeddings[q * dim + k] /= static_cast<float>(std::sqrt(n2));
  }
}

void fillSyntheticFrame(const SyntheticStreamShape& shape, int k, dataflow::ObservationMsg& o,
                        dataflow::PatchEmbeddingsMsg& p, dataflow::PoseMsg& q) {
  const std::uint64_t seq = static_cast<std::uint64_t>(k) + 1;
  const std::size_t pixels = static_cast<std::size_t>(shape.width_px) * shape.height_px;
  o.header.source_seq = seq;
  o.width_px = shape.width_px;
  o.height_px = shape.height_px;
  o.depth_m.assign(pixels, 2.0f + 0.2f * static_cast<float>(k % 3));
  o.rgb.assign(pixels * 3, 128);
  o.intrinsics = CameraIntrinsics::fromHorizontalFov(shape.width_px, shape.height_px, 90.0);
  const double yaw = 0.25 * k;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  // Optical axis (camera z) horizontal along the yaw direction; camera y points down.
  const Eigen::Vector3d z(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d y(0.0, 0.0, -1.0);
  T.block<3, 1>(0, 0) = y.cross(z);
  T.block<3, 1>(0, 1) = y;
  T.block<3, 1>(0, 2) = z;
  T.block<3, 1>(0, 3) = Eigen::Vector3d(0.3 * k, 0.1 * k, 1.2);
  o.T_W_C = T;
  p.header = o.header;
  p.rows = shape.patch_rows;
  p.cols = shape.patch_cols;
  p.dim = shape.feature_dim;
  p.data.resize(static_cast<std::size_t>(shape.patch_rows) * shape.patch_cols * shape.feature_dim);
  for (std::size_t i = 0; i < p.data.size(); ++i) p.data[i] = hashUniform(seq * 1000003 + i);
  q.header = o.header;  // the camera pose of the frame (what select steers by)
  q.T_W_C = o.T_W_C;
}

}  // namespace divnav::cli
