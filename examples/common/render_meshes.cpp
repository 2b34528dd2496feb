#include "render_meshes.h"

#include <GL/osmesa.h>
#include <stb/stb_image_write.h>

#include <GL/gl.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "engine/exceptions.h"
#include "engine/io/atomic_file.h"

namespace examples {
namespace {

struct ContextCloser {
    void operator()(osmesa_context* c) const { OSMesaDestroyContext(c); }
};

// Column-major 4 × 4 matrices for glLoadMatrixd.
Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& at,
                        const Eigen::Vector3d& up) {
    const Eigen::Vector3d f = (at - eye).normalized();
    const Eigen::Vector3d s = f.cross(up).normalized();
    const Eigen::Vector3d u = s.cross(f);
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<1, 3>(0, 0) = s.transpose();
    m.block<1, 3>(1, 0) = u.transpose();
    m.block<1, 3>(2, 0) = -f.transpose();
    m(0, 3) = -s.dot(eye);
    m(1, 3) = -u.dot(eye);
    m(2, 3) = f.dot(eye);
    return m;
}

Eigen::Matrix4d perspective(double fovy, double aspect, double near, double far) {
    const double f = 1 / std::tan(fovy / 2);
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    m(0, 0) = f / aspect;
    m(1, 1) = f;
    m(2, 2) = (far + near) / (near - far);
    m(2, 3) = 2 * far * near / (near - far);
    m(3, 2) = -1;
    return m;
}

}  // namespace

void render_png(std::span<const ShadedMesh> meshes, const View& view,
                const std::filesystem::path& path) {
    for (const ShadedMesh& s : meshes)
        if (s.normals.size() != s.mesh->points_world.size() ||
            s.colours.size() != s.mesh->points_world.size())
            throw isoray::InvalidInput("render: normals and colours must be one per vertex");
    const int w = view.width, h = view.height;
    std::unique_ptr<osmesa_context, ContextCloser> ctx(
        OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr));
    if (!ctx) throw isoray::IoError("render: OSMesa could not make a context");
    std::vector<unsigned char> pixels(std::size_t(w) * std::size_t(h) * 4);
    if (!OSMesaMakeCurrent(ctx.get(), pixels.data(), GL_UNSIGNED_BYTE, w, h))
        throw isoray::IoError("render: OSMesa could not make its context current");

    glViewport(0, 0, w, h);
    glClearColor(0.78f, 0.86f, 0.95f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glMatrixMode(GL_PROJECTION);
    const Eigen::Matrix4d proj = perspective(view.fovy, double(w) / h, view.near, view.far);
    glLoadMatrixd(proj.data());
    glMatrixMode(GL_MODELVIEW);
    // The light is set after the view matrix, so it stays fixed in the world.
    const Eigen::Matrix4d m = look_at(view.eye, view.at, view.up);
    glLoadMatrixd(m.data());
    const GLfloat light[4] = {view.light.x(), view.light.y(), view.light.z(), 0};  // directional
    const GLfloat ambient[4] = {0.30f, 0.30f, 0.32f, 1};
    const GLfloat diffuse[4] = {0.80f, 0.80f, 0.78f, 1};
    glLightfv(GL_LIGHT0, GL_POSITION, light);
    glLightfv(GL_LIGHT0, GL_AMBIENT, ambient);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);  // cave walls seen from inside
    glShadeModel(GL_SMOOTH);

    glBegin(GL_TRIANGLES);
    for (const ShadedMesh& s : meshes) {
        const isoray::IndexedMesh& mesh = *s.mesh;
        const auto vertex = [&](std::uint32_t v) {
            const Eigen::Vector3d& p = mesh.points_world[v];
            glColor3f(s.colours[v].x(), s.colours[v].y(), s.colours[v].z());
            glNormal3f(s.normals[v].x(), s.normals[v].y(), s.normals[v].z());
            glVertex3d(p.x(), p.y(), p.z());
        };
        for (const auto& t : mesh.triangles)
            for (const auto v : t) vertex(v);
        for (const auto& q : mesh.quads)
            for (const int i : {0, 1, 2, 0, 2, 3}) vertex(q[std::size_t(i)]);
    }
    glEnd();
    glFinish();

    // OpenGL's rows run bottom-up; PNG's top-down.
    std::vector<unsigned char> rows(pixels.size());
    const std::size_t stride = std::size_t(w) * 4;
    for (int y = 0; y < h; ++y)
        std::copy_n(pixels.data() + std::size_t(h - 1 - y) * stride, stride,
                    rows.data() + std::size_t(y) * stride);
    isoray::write_file_atomically(path, [&](const std::filesystem::path& tmp) {
        return stbi_write_png(tmp.string().c_str(), w, h, 4, rows.data(), int(stride)) != 0;
    });
}

}  // namespace examples
