#include "visnav/sim/renderer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/sim/shadow_map.hpp"

namespace visnav::sim {

namespace {

// A vertex after transformation into the optical frame (before / after near clipping).
struct ClipVertex {
  double x, y, z, u, v;
};

// Screen-space vertex: pixel position and the attributes that are affine in screen space.
struct ScreenVertex {
  double x, y, q, s, t;  // q = 1/z, s = u/z, t = v/z
};

enum Filter { kNearest = 0, kBilinear = 1, kNearestMip = 2, kTrilinear = 3 };

struct TriangleTexture {
  detail::LevelView levels[16];
  int level_count = 1;
  double w0 = 1, h0 = 1;  // level-0 size (texels), for the uv derivatives
};

/// log2 accurate to ~0.005 from the float's exponent and a quadratic in the mantissa: the mip
/// level only needs to be smooth, and std::log2 per pixel would cost as much as the texture fetch.
inline float fast_log2(float x) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  const float e = static_cast<float>(static_cast<int>(bits >> 23) - 127);
  const float m = std::bit_cast<float>((bits & 0x007fffffu) | 0x3f800000u) - 1.0f;
  return e + m * (1.0f + 0.3466f * (1.0f - m));
}

// kPow2: a tiled texture whose levels are all powers of two (no wrap test per texel).
// Hot loop: kept whole so the per-span state (q, s, t, the fixed-point uv) stays in one body.
template <bool kRepeat, bool kPow2, int kFilter>
void raster_triangle(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c,
                     const TriangleTexture& tex, cv::Mat& colour, cv::Mat& inv_z) {
  const double area2 = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (!(std::abs(area2) > 1e-12)) return;
  const int W = colour.cols, H = colour.rows;
  const double ymin = std::min({a.y, b.y, c.y}), ymax = std::max({a.y, b.y, c.y});
  const int y0 = std::max(0, static_cast<int>(std::ceil(ymin - 1e-9)));
  const int y1 = std::min(H - 1, static_cast<int>(std::floor(ymax + 1e-9)));
  if (y0 > y1) return;
  const double xmin = std::min({a.x, b.x, c.x}), xmax = std::max({a.x, b.x, c.x});
  if (xmax < -1e-9 || xmin > W - 1 + 1e-9) return;

  // Affine screen-space gradients of q, s, t (perspective-correct interpolation).
  const double inv_area = 1.0 / area2;
  const double e1x = b.x - a.x, e1y = b.y - a.y, e2x = c.x - a.x, e2y = c.y - a.y;
  auto grad = [&](double fa, double fb, double fc, double& fx, double& fy) {
    fx = ((fb - fa) * e2y - (fc - fa) * e1y) * inv_area;
    fy = ((fc - fa) * e1x - (fb - fa) * e2x) * inv_area;
  };
  double qx, qy, sx, sy, tx, ty;
  grad(a.q, b.q, c.q, qx, qy);
  grad(a.s, b.s, c.s, sx, sy);
  grad(a.t, b.t, c.t, tx, ty);

  // Edge functions E = A x + B y + C, >= 0 inside.
  const double sign = area2 > 0 ? 1.0 : -1.0;
  double A[3], B[3], C[3];
  const ScreenVertex* v[3] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    const ScreenVertex& P = *v[i];
    const ScreenVertex& Q = *v[(i + 1) % 3];
    A[i] = -sign * (Q.y - P.y);
    B[i] = sign * (Q.x - P.x);
    C[i] = -(A[i] * P.x + B[i] * P.y);
  }

  // Spans of up to kSpan pixels: exact perspective uv at both ends, fixed-point linear stepping
  // in between when that is within 1/64 texel of exact (else exact per pixel): one division per
  // span instead of per pixel. Mip level per span, from the exact uv derivatives at its start.
  constexpr int kSpan = 8;
  constexpr bool kMip = kFilter == kNearestMip || kFilter == kTrilinear;
  constexpr bool kLinearFilter = kFilter == kBilinear || kFilter == kTrilinear;
  for (int y = y0; y <= y1; ++y) {
    double xl = 0.0, xr = W - 1.0;
    bool empty = false;
    for (int i = 0; i < 3; ++i) {
      const double r = B[i] * y + C[i];  // A x + r >= 0
      if (A[i] > 0)
        xl = std::max(xl, -r / A[i]);
      else if (A[i] < 0)
        xr = std::min(xr, -r / A[i]);
      else if (r < 0)
        empty = true;
    }
    if (empty) continue;
    const int x0 = static_cast<int>(std::ceil(xl - 1e-9));
    const int x1 = static_cast<int>(std::floor(xr + 1e-9));
    if (x0 > x1) continue;
    const double dx = x0 - a.x, dy = y - a.y;
    double q = a.q + qx * dx + qy * dy;
    double s = a.s + sx * dx + sy * dy;
    double t = a.t + tx * dx + ty * dy;
    float* zrow = inv_z.ptr<float>(y);
    std::uint8_t* crow = colour.ptr<std::uint8_t>(y);
    for (int x = x0; x <= x1;) {
      const int n = std::min(kSpan, x1 - x + 1);
      const double iqa = 1.0 / q;
      const double ua = s * iqa, va = t * iqa;
      int level = 0, frac = 0;
      if constexpr (kMip) {
        // uv derivatives: d(s/q)/dx = (s_x - u q_x) / q.
        const double dudx = (sx - ua * qx) * iqa * tex.w0, dvdx = (tx - va * qx) * iqa * tex.h0;
        const double dudy = (sy - ua * qy) * iqa * tex.w0, dvdy = (ty - va * qy) * iqa * tex.h0;
        const float rho2 =
            static_cast<float>(std::max(dudx * dudx + dvdx * dvdx, dudy * dudy + dvdy * dvdy));
        if (rho2 > 1.0f) {
          const float lod = 0.5f * fast_log2(rho2);
          if constexpr (kFilter == kTrilinear) {
            level = static_cast<int>(lod);
            frac = static_cast<int>((lod - level) * 256.0f);
            if (level >= tex.level_count - 1) level = tex.level_count - 1, frac = 0;
          } else {
            level = std::min(tex.level_count - 1, static_cast<int>(lod + 0.5f));
          }
        }
      }
      // Copies, not references: the pixel stores (uint8_t) may alias anything, so fields read
      // through a reference would be reloaded for every pixel.
      const detail::LevelView L = tex.levels[level];
      const detail::LevelView L2 = tex.levels[std::min(level + 1, tex.level_count - 1)];
      // Shades a pixel that passed the depth test (qf: its 1/z).
      auto shade = [&](int xx, float qf, std::int64_t U, std::int64_t V, std::int64_t U2,
                       std::int64_t V2) {
        zrow[xx] = qf;
        std::uint8_t* px = crow + 3 * xx;
        if constexpr (kFilter == kBilinear) {
          detail::fetch_bilinear_bgr<kRepeat, kPow2>(L, U, V, px);
          return;
        }
        int out[3];
        if constexpr (kLinearFilter) {
          detail::fetch_bilinear<kRepeat, kPow2>(L, U, V, out);
          if constexpr (kFilter == kTrilinear) {
            if (frac > 0) {
              int o2[3];
              detail::fetch_bilinear<kRepeat, kPow2>(L2, U2, V2, o2);
              for (int k = 0; k < 3; ++k) out[k] = (out[k] * (256 - frac) + o2[k] * frac) >> 8;
            }
          }
        } else {
          detail::fetch_nearest<kRepeat, kPow2>(L, U, V, out);
        }
        px[0] = static_cast<std::uint8_t>((out[0] + 128) >> 8);
        px[1] = static_cast<std::uint8_t>((out[1] + 128) >> 8);
        px[2] = static_cast<std::uint8_t>((out[2] + 128) >> 8);
      };
      const bool two = kFilter == kTrilinear && frac > 0;
      bool linear = n == 1;
      double ub = ua, vb = va, qb = q;
      if (n > 1) {
        qb = q + qx * (n - 1);
        const double iqb = 1.0 / qb;
        ub = (s + sx * (n - 1)) * iqb;
        vb = (t + tx * (n - 1)) * iqb;
        // Max deviation of the perspective curve from its chord ~ |delta uv| |q_b - q_a| /
        // (q_a + q_b) / 2 (exact to first order in the q change).
        const double duv = std::abs(ub - ua) * L.w + std::abs(vb - va) * L.h;
        linear = duv * std::abs(qb - q) < (1.0 / 32.0) * (q + qb);
      }
      if (linear) {
        std::int64_t U = detail::to_fixed(ua, L.w), V = detail::to_fixed(va, L.h);
        const std::int64_t dU = n > 1 ? (detail::to_fixed(ub, L.w) - U) / (n - 1) : 0;
        const std::int64_t dV = n > 1 ? (detail::to_fixed(vb, L.h) - V) / (n - 1) : 0;
        std::int64_t U2 = 0, V2 = 0, dU2 = 0, dV2 = 0;
        if (two) {
          U2 = detail::to_fixed(ua, L2.w);
          V2 = detail::to_fixed(va, L2.h);
          dU2 = n > 1 ? (detail::to_fixed(ub, L2.w) - U2) / (n - 1) : 0;
          dV2 = n > 1 ? (detail::to_fixed(vb, L2.h) - V2) / (n - 1) : 0;
        }
        for (int k = 0; k < n; ++k, q += qx, U += dU, V += dV, U2 += dU2, V2 += dV2) {
          const float qf = static_cast<float>(q);
          if (qf > zrow[x + k]) shade(x + k, qf, U, V, U2, V2);
        }
      } else {
        // Depth test first: an occluded pixel needs no division.
        for (int k = 0; k < n; ++k, q += qx, s += sx, t += tx) {
          const float qf = static_cast<float>(q);
          if (!(qf > zrow[x + k])) continue;
          const double iq = 1.0 / q, u = s * iq, v = t * iq;
          shade(x + k, qf, detail::to_fixed(u, L.w), detail::to_fixed(v, L.h),
                two ? detail::to_fixed(u, L2.w) : 0, two ? detail::to_fixed(v, L2.h) : 0);
        }
        s -= sx * n;
        t -= tx * n;
      }
      s += sx * n;
      t += tx * n;
      x += n;
    }
  }
}

using RasterFn = void (*)(const ScreenVertex&, const ScreenVertex&, const ScreenVertex&,
                          const TriangleTexture&, cv::Mat&, cv::Mat&);

RasterFn pick_raster(bool repeat, bool pow2, int filter) {
  static constexpr RasterFn kTable[3][4] = {
      {raster_triangle<false, false, 0>, raster_triangle<false, false, 1>,
       raster_triangle<false, false, 2>, raster_triangle<false, false, 3>},
      {raster_triangle<true, false, 0>, raster_triangle<true, false, 1>,
       raster_triangle<true, false, 2>, raster_triangle<true, false, 3>},
      {raster_triangle<true, true, 0>, raster_triangle<true, true, 1>,
       raster_triangle<true, true, 2>, raster_triangle<true, true, 3>}};
  return kTable[repeat ? (pow2 ? 2 : 1) : 0][filter];
}

/// Clips a polygon against z >= near (Sutherland-Hodgman); returns the vertex count (<= 4).
int clip_near(const ClipVertex* in, int n, double near, ClipVertex* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const ClipVertex& P = in[i];
    const ClipVertex& Q = in[(i + 1) % n];
    const bool pin = P.z >= near, qin = Q.z >= near;
    if (pin) out[m++] = P;
    if (pin != qin) {
      const double t = (near - P.z) / (Q.z - P.z);
      out[m++] = {P.x + t * (Q.x - P.x), P.y + t * (Q.y - P.y), near, P.u + t * (Q.u - P.u),
                  P.v + t * (Q.v - P.v)};
    }
  }
  return m;
}

// The texture's level views into `tex` and the rasteriser for its wrap, sizes and `filter`.
RasterFn bind_texture(const Texture& T, bool mipmaps, int filter, TriangleTexture& tex) {
  tex.level_count = mipmaps ? std::min(16, T.level_count()) : 1;
  for (int l = 0; l < tex.level_count; ++l) tex.levels[l] = detail::level_view(T, l);
  tex.w0 = T.width();
  tex.h0 = T.height();
  bool pow2 = true;
  for (int l = 0; l < tex.level_count; ++l)
    pow2 = pow2 && tex.levels[l].wmask >= 0 && tex.levels[l].hmask >= 0;
  return pick_raster(T.wrap == Wrap::kRepeat, pow2, filter);
}

}  // namespace

Renderer::Renderer(const camera::PinholeCamera& camera, RenderOptions options)
    : camera_(camera), options_(options) {
  const RenderOptions& o = options_;
  require(o.supersample >= 1 && o.supersample <= 8, "render supersample {} out of range 1..8",
          o.supersample);
  require(std::isfinite(o.noise_sigma) && o.noise_sigma >= 0,
          "render noise_sigma {} must be finite and >= 0", o.noise_sigma);
  require(std::isfinite(o.near_m) && std::isfinite(o.far_m) && o.near_m > 0 && o.far_m > o.near_m,
          "render clip planes near={} far={} must satisfy 0 < near < far", o.near_m, o.far_m);
  inv_far_ = static_cast<float>(1.0 / o.far_m);
  if (o.sun.shadows) o.sun.validate();
  const camera::Intrinsics& K = camera_.intrinsics();
  const int k = o.supersample;
  hi_K_ = k == 1 ? K : K.scaled(K.width * k, K.height * k);
  hi_K_.validate();
  distorted_ = !camera_.distortion().is_zero();
  raster_K_ = hi_K_;
  if (distorted_) {
    // For every hi-res distorted pixel, the undistorted normalised ray; the raster camera is
    // the pinhole camera with the same focal lengths that covers all those rays.
    const camera::PinholeCamera hi_cam(hi_K_, camera_.distortion());
    map_xy_.create(hi_K_.height, hi_K_.width, CV_32FC2);
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    std::vector<Eigen::Vector2d> xn(static_cast<std::size_t>(hi_K_.width) * hi_K_.height);
    for (int y = 0; y < hi_K_.height; ++y)
      for (int x = 0; x < hi_K_.width; ++x) {
        const Eigen::Vector2d n = hi_cam.pixel_to_normalized({x, y});
        xn[static_cast<std::size_t>(y) * hi_K_.width + x] = n;
        const double u = hi_K_.fx * n.x() + hi_K_.cx, v = hi_K_.fy * n.y() + hi_K_.cy;
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
      }
    // Margin of 2 pixels for bilinear remapping; at most 3x the image each way (a wilder lens
    // would need a non-pinhole raster: rays beyond show the background).
    const double lim_u = 1.0 * hi_K_.width, lim_v = 1.0 * hi_K_.height;
    umin = std::max(umin - 2, -lim_u);
    vmin = std::max(vmin - 2, -lim_v);
    umax = std::min(umax + 2, hi_K_.width - 1 + lim_u);
    vmax = std::min(vmax + 2, hi_K_.height - 1 + lim_v);
    const int ox = static_cast<int>(std::floor(umin)), oy = static_cast<int>(std::floor(vmin));
    raster_K_.cx = hi_K_.cx - ox;
    raster_K_.cy = hi_K_.cy - oy;
    raster_K_.width = static_cast<int>(std::ceil(umax)) - ox + 1;
    raster_K_.height = static_cast<int>(std::ceil(vmax)) - oy + 1;
    raster_K_.validate();
    for (int y = 0; y < hi_K_.height; ++y) {
      auto* m = map_xy_.ptr<cv::Vec2f>(y);
      for (int x = 0; x < hi_K_.width; ++x) {
        const Eigen::Vector2d& n = xn[static_cast<std::size_t>(y) * hi_K_.width + x];
        m[x] = cv::Vec2f(static_cast<float>(raster_K_.fx * n.x() + raster_K_.cx),
                         static_cast<float>(raster_K_.fy * n.y() + raster_K_.cy));
      }
    }
    cv::convertMaps(map_xy_, cv::Mat(), map_fixed1_, map_fixed2_, CV_16SC2);
  }
  colour_.create(raster_K_.height, raster_K_.width, CV_8UC3);
  inv_z_.create(raster_K_.height, raster_K_.width, CV_32F);
}

Renderer::Renderer(const Renderer& o)
    : camera_(o.camera_),
      options_(o.options_),
      hi_K_(o.hi_K_),
      raster_K_(o.raster_K_),
      distorted_(o.distorted_),
      inv_far_(o.inv_far_),
      map_xy_(o.map_xy_),  // read-only after construction: sharing is safe
      map_fixed1_(o.map_fixed1_),
      map_fixed2_(o.map_fixed2_),
      shadows_(o.shadows_),
      shadow_world_(o.shadow_world_),
      shadow_triangles_(o.shadow_triangles_) {
  colour_.create(raster_K_.height, raster_K_.width, CV_8UC3);
  inv_z_.create(raster_K_.height, raster_K_.width, CV_32F);
}

Renderer& Renderer::operator=(const Renderer& o) {
  if (this != &o) *this = Renderer(o);
  return *this;
}

void Renderer::rasterise(const World& world, const Eigen::Isometry3d& world_T_camera, double time_s,
                         cv::Mat& colour) {
  const cv::Vec3b bg = options_.background;
  colour.setTo(cv::Scalar(bg[0], bg[1], bg[2]));
  inv_z_.setTo(cv::Scalar(inv_far_));
  cull_triangles(world, world_T_camera, time_s);
  draw_triangles(world, colour);
  if (options_.sun.shadows) shade_shadows(world, world_T_camera, colour);
}

void Renderer::shade_shadows(const World& world, const Eigen::Isometry3d& world_T_camera,
                             cv::Mat& colour) {
  if (!shadows_ || shadow_world_ != &world || shadow_triangles_ != world.triangles().size()) {
    shadows_ = std::make_shared<const ShadowMap>(world, options_.sun);
    shadow_world_ = &world;
    shadow_triangles_ = world.triangles().size();
  }
  const ShadowMap& map = *shadows_;
  const camera::Intrinsics& K = raster_K_;
  const Eigen::Matrix3d R = world_T_camera.linear();
  const Eigen::Vector3d C = world_T_camera.translation();
  const float ambient = static_cast<float>(options_.sun.ambient);
  for (int y = 0; y < colour.rows; ++y) {
    const float* q = inv_z_.ptr<float>(y);
    cv::Vec3b* px = colour.ptr<cv::Vec3b>(y);
    // The ray of pixel (x, y) is R ((x - cx) / fx, (y - cy) / fy, 1): affine in x along a row.
    const Eigen::Vector3d row0 = R * Eigen::Vector3d(-K.cx / K.fx, (y - K.cy) / K.fy, 1.0);
    const Eigen::Vector3d step = R.col(0) / K.fx;
    for (int x = 0; x < colour.cols; ++x) {
      if (!(q[x] > inv_far_)) continue;  // sky
      if (map.lit(C + (row0 + x * step) / q[x])) continue;
      for (int ch = 0; ch < 3; ++ch)
        px[x][ch] = static_cast<std::uint8_t>(std::lround(ambient * px[x][ch]));
    }
  }
}

void Renderer::cull_triangles(const World& world, const Eigen::Isometry3d& world_T_camera,
                              double time_s) {
  const Eigen::Isometry3d camera_T_world = world_T_camera.inverse();
  const Eigen::Matrix3d R = camera_T_world.linear();
  const Eigen::Vector3d tr = camera_T_world.translation();
  const auto& tris = world.triangles();
  const std::size_t n = tris.size();
  // A moving mesh is a translated one: fold its offset into the translation (p' = R (p + d) + t).
  // Static meshes keep `tr` itself, so a static world renders exactly as before.
  const bool moving = world.has_motion();
  if (moving) {
    mesh_tr_.assign(static_cast<std::size_t>(world.mesh_count()), tr);
    for (int m = 0; m < world.mesh_count(); ++m) {
      const Eigen::Vector3d d = world.mesh_offset(m, time_s);
      if (!d.isZero(0.0)) mesh_tr_[static_cast<std::size_t>(m)] = tr + R * d;
    }
  }
  cam_pts_.resize(3 * n);
  order_.clear();
  const double near = options_.near_m, far = options_.far_m;
  const camera::Intrinsics& K = raster_K_;
  // Frustum side planes through the optical centre (homogeneous tests, valid for any z).
  const double l_off = K.cx + 0.5, r_off = K.cx - (K.width - 0.5);
  const double t_off = K.cy + 0.5, b_off = K.cy - (K.height - 0.5);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d* p = &cam_pts_[3 * i];
    int out_l = 0, out_r = 0, out_t = 0, out_b = 0, behind = 0, beyond = 0;
    double zmin = 1e300;
    const Eigen::Vector3d& t_i = moving ? mesh_tr_[static_cast<std::size_t>(tris[i].mesh)] : tr;
    for (int k = 0; k < 3; ++k) {
      p[k] = R * tris[i].p[k] + t_i;
      const double x = p[k].x(), y = p[k].y(), z = p[k].z();
      out_l += K.fx * x + l_off * z < 0;
      out_r += K.fx * x + r_off * z > 0;
      out_t += K.fy * y + t_off * z < 0;
      out_b += K.fy * y + b_off * z > 0;
      behind += z < near;
      beyond += z > far;
      zmin = std::min(zmin, z);
    }
    if (out_l == 3 || out_r == 3 || out_t == 3 || out_b == 3 || behind == 3 || beyond == 3)
      continue;
    order_.emplace_back(static_cast<float>(zmin), static_cast<int>(i));
  }
  // Front to back: occluded pixels fail the depth test before any texture fetch.
  std::sort(order_.begin(), order_.end());
}

void Renderer::draw_triangles(const World& world, cv::Mat& colour) {
  const auto& tris = world.triangles();
  const double near = options_.near_m;
  const camera::Intrinsics& K = raster_K_;
  const int filter = (options_.bilinear ? 1 : 0) + (options_.mipmaps ? 2 : 0);
  TriangleTexture tex;
  int tex_id = -1;
  RasterFn fn = nullptr;
  for (const auto& [zmin, i] : order_) {
    const Triangle& tri = tris[i];
    if (tri.texture != tex_id) {
      tex_id = tri.texture;
      fn = bind_texture(world.texture(tex_id), options_.mipmaps, filter, tex);
    }
    ClipVertex in[3], clipped[4];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = cam_pts_[3 * i + k];
      in[k] = {p.x(), p.y(), p.z(), tri.uv[k].x(), tri.uv[k].y()};
    }
    const int m =
        zmin >= near ? (std::copy(in, in + 3, clipped), 3) : clip_near(in, 3, near, clipped);
    if (m < 3) continue;
    ScreenVertex sv[4];
    for (int k = 0; k < m; ++k) {
      const ClipVertex& c = clipped[k];
      const double q = 1.0 / c.z;
      sv[k] = {K.fx * c.x * q + K.cx, K.fy * c.y * q + K.cy, q, c.u * q, c.v * q};
    }
    for (int k = 1; k + 1 < m; ++k) fn(sv[0], sv[k], sv[k + 1], tex, colour, inv_z_);
  }
}

void Renderer::render(const World& world, const Eigen::Isometry3d& world_T_camera, cv::Mat& bgr_out,
                      Rng* noise_rng, cv::Mat* depth_out, double time_s) {
  require(world_T_camera.matrix().allFinite(), "render pose is not finite");
  require(std::isfinite(time_s), "render time is not finite");
  const int W = camera_.width(), H = camera_.height(), k = options_.supersample;
  const bool direct = k == 1 && !distorted_;
  bgr_out.create(H, W, CV_8UC3);
  cv::Mat& raster = direct ? bgr_out : colour_;
  rasterise(world, world_T_camera, time_s, raster);

  const cv::Mat* hi_colour = &colour_;
  const cv::Mat* hi_q = &inv_z_;
  if (distorted_) {
    const cv::Vec3b bg = options_.background;
    cv::remap(colour_, hi_colour_, map_fixed1_, map_fixed2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar(bg[0], bg[1], bg[2]));
    hi_colour = &hi_colour_;
    if (depth_out) {
      cv::remap(inv_z_, hi_inv_z_, map_xy_, cv::Mat(), cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                cv::Scalar(inv_far_));
      hi_q = &hi_inv_z_;
    }
  }
  if (k > 1)
    cv::resize(*hi_colour, bgr_out, cv::Size(W, H), 0, 0, cv::INTER_AREA);
  else if (!direct)
    hi_colour->copyTo(bgr_out);

  if (noise_rng && options_.noise_sigma > 0) {
    noise_.create(H, W, CV_32FC3);
    cv::RNG cv_rng(noise_rng->next());
    cv_rng.fill(noise_, cv::RNG::NORMAL, 0.0, options_.noise_sigma);
    for (int y = 0; y < H; ++y) {
      std::uint8_t* p = bgr_out.ptr<std::uint8_t>(y);
      const float* nz = noise_.ptr<float>(y);
      for (int x = 0; x < 3 * W; ++x) p[x] = cv::saturate_cast<std::uint8_t>(p[x] + nz[x]);
    }
  }

  if (depth_out) {
    depth_out->create(H, W, CV_32F);
    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (int y = 0; y < H; ++y) {
      float* d = depth_out->ptr<float>(y);
      if (k == 1) {
        const float* q = hi_q->ptr<float>(y);
        for (int x = 0; x < W; ++x) d[x] = q[x] > inv_far_ ? 1.0f / q[x] : kInf;
        continue;
      }
      // 1/z is affine in the image for a plane, so the mean 1/z of the k x k samples is 1/z at
      // the pixel centre; pixels mostly off any surface are misses.
      for (int x = 0; x < W; ++x) {
        double sum = 0.0;
        int hits = 0;
        for (int j = 0; j < k; ++j) {
          const float* q = hi_q->ptr<float>(y * k + j) + x * k;
          for (int i = 0; i < k; ++i)
            if (q[i] > inv_far_) {
              sum += q[i];
              ++hits;
            }
        }
        d[x] = 2 * hits >= k * k ? static_cast<float>(hits / sum) : kInf;
      }
    }
  }
}

}  // namespace visnav::sim
