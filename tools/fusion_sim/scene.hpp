#pragma once
// The scene both the camera and the lidar see: convex solids (buildings, walls, tree trunks and crowns, poles)
// and open ground triangles, all made of planar faces with a texture mapping. The renderer rasterizes the faces;
// the lidar intersects rays with the same planes, through a uniform grid over x, y.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <utility>
#include <vector>

#include "texture.hpp"

namespace lvio::sim {

struct Material {
  const Texture* albedo = nullptr;  // grey level 0-255
  const LazyTexture* lazy_albedo = nullptr;  // instead, made when first seen
  const Texture* detail = nullptr;  // multiplier value/128 (nullptr: none)
  float shade = 1.0f;               // Lambertian sun + sky factor of the face
  // Lidar reflectance: a + b * (albedo * detail / 255)^2, times the incidence term.
  float refl_a = 0.1f, refl_b = 0.5f;

  const Texture* albedo_texture() const { return lazy_albedo ? &lazy_albedo->get() : albedo; }
};

// A convex planar polygon with a linear texture mapping: u = (p - tex_origin) . tex_u, v likewise, in texels.
struct Face {
  std::vector<Eigen::Vector3d> vertices;  // counter-clockwise seen from the outside (the normal's side)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;  // normal . p = offset on the plane
  Eigen::Vector3d tex_origin = Eigen::Vector3d::Zero(), tex_u = Eigen::Vector3d::Zero(),
                  tex_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d detail_u = Eigen::Vector3d::Zero(), detail_v = Eigen::Vector3d::Zero();  // from the world origin
  Material material;
  bool visible = true;  // false for faces that only close a solid (a building's floor)
  // Inward edge planes for the point-in-polygon test of open faces.
  std::vector<Eigen::Vector3d> edge_normals;
  std::vector<double> edge_offsets;

  void finish();  // computes normal, offset and edge planes from the vertices
  Eigen::Vector2f uv(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - tex_origin;
    return {static_cast<float>(d.dot(tex_u)), static_cast<float>(d.dot(tex_v))};
  }
  Eigen::Vector2f detail_uv(const Eigen::Vector3d& p) const {
    return {static_cast<float>(p.dot(detail_u)), static_cast<float>(p.dot(detail_v))};
  }
};

struct Solid {
  std::vector<Face> faces;  // a closed convex polytope: the intersection of the faces' half-spaces
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  // bounding box
  void finish();
};

struct RayHit {
  double t = 0;
  const Face* face = nullptr;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

class Scene {
 public:
  std::vector<Solid> solids;
  std::vector<Face> ground;  // open faces seen from above (one-sided)

  // Builds the uniform grid; call after the geometry is complete.
  void build_grid(double cell_size = 4.0);
  // First hit along origin + t * dir (dir unit) with t in (t_min, t_max].
  bool raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min, double t_max,
               RayHit& hit) const;
  // Lidar reflectance at a hit (0-1, before the incidence term).
  static float reflectance(const RayHit& hit);

  double cell_size() const { return cell_; }
  Eigen::Vector2d grid_min() const { return {gx0_, gy0_}; }
  int grid_nx() const { return nx_; }
  int grid_ny() const { return ny_; }

 private:
  double cell_ = 4.0, gx0_ = 0, gy0_ = 0;
  int nx_ = 0, ny_ = 0;
  // Compressed rows: items of cell c are entries [start[c], start[c+1]); >= 0 solid index, < 0 ground ~index.
  std::vector<int> start_, items_;
  std::vector<std::pair<double, double>> cell_z_;  // lowest and highest z of each cell's items
  // Compact copies of the geometry for the ray tests (faces are large and scattered in memory).
  struct SolidRef {
    Eigen::Vector3d lo, hi;
    int first_plane, planes;
  };
  struct Plane {
    Eigen::Vector3d n;
    double d;
  };
  struct Triangle {
    Plane plane;
    Plane edges[3];
  };
  std::vector<SolidRef> solid_refs_;
  std::vector<Plane> planes_;
  std::vector<Triangle> triangles_;
};

// Builders of convex solids. heading is the angle of the local x axis from the world x axis (rad).
struct BoxFaces {
  Material side, top;
  // Texture mapping of the vertical faces: texels per metre and the height at which v = 0 (the texture's top).
  double side_texels_per_m = 64, side_v_top = 16, side_u_offset = 0;
  double top_texels_per_m = 32;
  double detail_texels_per_m = 0;  // 0: no detail mapping on the sides
};
Solid make_box(const Eigen::Vector3d& base_centre, double heading, double length, double width, double height,
               const BoxFaces& faces);
Solid make_prism(const Eigen::Vector3d& base_centre, double radius, int sides, double height, const Material& m,
                 double texels_per_m);
Solid make_ellipsoid_crown(const Eigen::Vector3d& centre, double radius_xy, double radius_z, const Material& m,
                           double texels_per_m, double twist);

}  // namespace lvio::sim
