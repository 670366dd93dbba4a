#include "sim/model.h"

#include <algorithm>
#include <cmath>

#include "sim/error.h"
#include "sim/geometry.h"
#include "sim/world_file.h"

namespace mrsim::sim {

std::shared_ptr<const Model> Model::Load(const std::string& path, const ModelOptions& options) {
  Assets assets;
  WorldDef def = LoadWorldFile(path, &assets);
  return Compile(std::move(def), std::move(assets), options);
}

std::shared_ptr<const Model> Model::Compile(WorldDef def, Assets assets, const ModelOptions& options) {
  std::shared_ptr<Model> m(new Model());
  assets.LoadWorld(def);
  m->def_ = std::move(def);
  m->assets_ = std::move(assets);
  m->options_ = options;
  const WorldDef& d = m->def_;
  // UGVs in canonical order, checked as the physics backends need them.
  std::vector<const UgvDef*> order;
  for (const auto& u : d.ugvs) order.push_back(&u);
  std::sort(order.begin(), order.end(), [](const UgvDef* a, const UgvDef* b) { return a->name < b->name; });
  for (size_t i = 0; i < order.size(); ++i) {
    const UgvDef& u = *order[i];
    if (i > 0 && order[i - 1]->name == u.name) throw SimError("physics: duplicate UGV name \"" + u.name + "\"");
    if (!u.pose.xyz_m.allFinite() || !u.pose.rpy_rad.allFinite())
      throw SimError("physics: UGV \"" + u.name + "\" has a non-finite pose");
    if (!(std::isfinite(u.v_max_mps) && u.v_max_mps > 0 && std::isfinite(u.w_max_radps) && u.w_max_radps > 0))
      throw SimError("physics: UGV \"" + u.name + "\" needs finite v_max, w_max > 0");
    // No URDF: a point robot (sim/point_physics.h), with no drive structure.
    if (u.urdf_path.empty()) {
      m->ugvs_.push_back({u, nullptr, DiffDriveModel{}});
      continue;
    }
    auto urdf = m->assets_.FindUrdf(u.urdf_path);
    m->ugvs_.push_back({u, urdf, ExtractDiffDrive(*urdf)});
  }
  m->uavs_ = d.uavs;
  std::sort(m->uavs_.begin(), m->uavs_.end(), [](const UavDef& a, const UavDef& b) { return a.name < b.name; });
  m->obstacle_meshes_.resize(d.obstacles.size());
  for (size_t i = 0; i < d.obstacles.size(); ++i) {
    const ObstacleDef& o = d.obstacles[i];
    if (o.shape == ShapeKind::kMesh) m->obstacle_meshes_[i] = m->assets_.FindMesh(o.mesh_path, o.mesh_scale);
  }
  return m;
}

int Model::FindUgv(const std::string& name) const {
  for (size_t i = 0; i < ugvs_.size(); ++i)
    if (ugvs_[i].def.name == name) return static_cast<int>(i);
  return -1;
}

const planners::SdfGrid& Model::planner_sdf() const {
  std::call_once(sdf_once_, [this] {
    const Geometry geometry(*this);
    // The arena's edges bound the free space like walls (docs/world_format
    // decisions): the distance to the nearest edge, negative outside, enters
    // the field as one more obstacle surface.
    const Eigen::Vector2d lo = def_.arena_min_m, hi = def_.arena_max_m;
    const double z = options_.sdf_z_m;
    sdf_ = std::make_unique<planners::SdfGrid>(planners::SdfGrid::Sample(
        [&](double x, double y) {
          const double edge = std::min(std::min(x - lo.x(), hi.x() - x), std::min(y - lo.y(), hi.y() - y));
          return std::min({geometry.SignedDistance(Eigen::Vector3d(x, y, z)), edge, 1e3});
        },
        lo, hi, options_.sdf_cell_m, options_.sdf_safe_distance_m));
  });
  return *sdf_;
}

}  // namespace mrsim::sim
