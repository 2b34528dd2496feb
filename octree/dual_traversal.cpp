#include "octree/dual_traversal.h"

#include <cstddef>

namespace isoray::octree {
namespace {

// A cell of the padded tree during the recursion. Empty cells (padding and
// the root's neighbours) behave as leaves with no LeafId; they may lie
// outside the root, hence signed coordinates.
struct Node {
    enum class Kind : std::uint8_t { Empty, Leaf, Internal };
    Kind kind = Kind::Empty;
    int level = 0;
    std::array<std::int64_t, 3> min_finest{0, 0, 0};
    LeafRange range;

    bool is_internal() const { return kind == Kind::Internal; }
};

// Position p ∈ [0, 8) in a 2×2×2 arrangement of sub-cells: bit `axis`.
constexpr int bit(int p, int axis) { return (p >> axis) & 1; }
constexpr int with_bit(int p, int axis, int b) {
    return (p & ~(1 << axis)) | (b << axis);
}

// Position, in a 2×2×2 arrangement, of slot s of the edge along `axis`
// that crosses the arrangement at half t ∈ {0, 1} along that axis.
constexpr int slot_position(int axis, int t, int s) {
    return t << axis | kSlotQuadrant[s][0] << ((axis + 1) % 3) |
           kSlotQuadrant[s][1] << ((axis + 2) % 3);
}

class Traversal {
   public:
    Traversal(const Octree& tree, const MinimalEdgeVisitor* on_edge,
              const MinimalFaceVisitor* on_face)
        : tree_(tree),
          depth_(tree.depth()),
          on_edge_(on_edge),
          on_face_(on_face) {}

    // The root and, around it, empty root-sized neighbours: their shared
    // faces and edges are the boundary of the root.
    void run() {
        const Node root = classify(
            CellKey{}, {0, static_cast<std::uint32_t>(tree_.leaf_count())});
        const std::int64_t r = std::int64_t{1} << depth_;
        const auto neighbour = [&](std::array<std::int64_t, 3> offset) {
            Node n;
            for (int a = 0; a < 3; ++a) n.min_finest[a] = offset[a] * r;
            return n;
        };
        cell_proc(root);
        for (int a = 0; a < 3; ++a) {
            std::array<std::int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
            lo[a] = -1;
            hi[a] = 1;
            face_proc(neighbour(lo), root, a);
            face_proc(root, neighbour(hi), a);
        }
        for (int a = 0; a < 3; ++a) {
            const int u = (a + 1) % 3, v = (a + 2) % 3;
            for (int root_slot = 0; root_slot < 4; ++root_slot) {
                std::array<Node, 4> around;
                for (int s = 0; s < 4; ++s) {
                    std::array<std::int64_t, 3> off{0, 0, 0};
                    off[u] = kSlotQuadrant[s][0] - kSlotQuadrant[root_slot][0];
                    off[v] = kSlotQuadrant[s][1] - kSlotQuadrant[root_slot][1];
                    around[s] = s == root_slot ? root : neighbour(off);
                }
                edge_proc(around, a);
            }
        }
    }

   private:
    std::int64_t size_of(const Node& n) const {
        return std::int64_t{1} << (depth_ - n.level);
    }

    Node classify(const CellKey& key, LeafRange range) const {
        Node n;
        n.level = key.level;
        const IndexXyz m = min_corner_finest(key, depth_);
        for (int a = 0; a < 3; ++a) n.min_finest[a] = m[a];
        n.range = range;
        if (range.empty())
            n.kind = Node::Kind::Empty;
        else if (range.size() == 1 &&
                 tree_.leaf(LeafId{range.begin}).level == key.level)
            n.kind = Node::Kind::Leaf;
        else
            n.kind = Node::Kind::Internal;
        return n;
    }

    // Child k of an internal node; any other node stands for itself.
    Node child_or_self(const Node& n, int k) const {
        if (!n.is_internal()) return n;
        const int shift = depth_ - n.level;
        const CellKey key{
            static_cast<std::uint8_t>(n.level),
            {static_cast<std::uint32_t>(n.min_finest[0] >> shift),
             static_cast<std::uint32_t>(n.min_finest[1] >> shift),
             static_cast<std::uint32_t>(n.min_finest[2] >> shift)}};
        const CellKey c = key.child(k);
        return classify(c, tree_.leaves_in(c, n.range));
    }

    std::array<Node, 4> quad(const std::array<Node, 8>& sub, int axis,
                             int t) const {
        std::array<Node, 4> q;
        for (int s = 0; s < 4; ++s) q[s] = sub[slot_position(axis, t, s)];
        return q;
    }

    void cell_proc(const Node& n) {
        if (!n.is_internal()) return;
        std::array<Node, 8> sub;
        for (int p = 0; p < 8; ++p) sub[p] = child_or_self(n, p);
        for (int p = 0; p < 8; ++p) cell_proc(sub[p]);
        for (int a = 0; a < 3; ++a)
            for (int p = 0; p < 8; ++p)
                if (bit(p, a) == 0)
                    face_proc(sub[p], sub[with_bit(p, a, 1)], a);
        for (int a = 0; a < 3; ++a)
            for (int t = 0; t < 2; ++t) edge_proc(quad(sub, a, t), a);
    }

    // n0 is on the low side of the face (normal `axis`), n1 on the high side.
    void face_proc(const Node& n0, const Node& n1, int axis) {
        if (!n0.is_internal() && !n1.is_internal()) {
            report_face(n0, n1, axis);
            return;
        }
        // Sub-cells touching the face: n0's high half, n1's low half.
        std::array<Node, 8> sub;
        for (int p = 0; p < 8; ++p)
            sub[p] = bit(p, axis) == 0
                         ? child_or_self(n0, with_bit(p, axis, 1))
                         : child_or_self(n1, with_bit(p, axis, 0));
        for (int p = 0; p < 8; ++p)
            if (bit(p, axis) == 0)
                face_proc(sub[p], sub[with_bit(p, axis, 1)], axis);
        for (int e = 0; e < 3; ++e) {
            if (e == axis) continue;
            for (int t = 0; t < 2; ++t) edge_proc(quad(sub, e, t), e);
        }
    }

    // Four cells around a line along `axis`, in slot order.
    void edge_proc(const std::array<Node, 4>& n, int axis) {
        bool any_internal = false;
        for (const Node& c : n) any_internal = any_internal || c.is_internal();
        if (!any_internal) {
            report_edge(n, axis);
            return;
        }
        // Each cell's sub-cells touching the line: the quadrant facing it.
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        std::array<Node, 8> sub;
        for (int t = 0; t < 2; ++t)
            for (int s = 0; s < 4; ++s) {
                const int k = t << axis | (1 - kSlotQuadrant[s][0]) << u |
                              (1 - kSlotQuadrant[s][1]) << v;
                sub[slot_position(axis, t, s)] = child_or_self(n[s], k);
            }
        for (int t = 0; t < 2; ++t) edge_proc(quad(sub, axis, t), axis);
    }

    void report_edge(const std::array<Node, 4>& n, int axis) {
        if (on_edge_ == nullptr) return;
        int smallest = 0;
        bool any_leaf = false;
        for (int s = 0; s < 4; ++s) {
            any_leaf = any_leaf || n[s].kind == Node::Kind::Leaf;
            if (n[s].level > n[smallest].level) smallest = s;
        }
        if (!any_leaf) return;
        const Node& m = n[smallest];
        const std::int64_t size = size_of(m);
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        std::array<std::int64_t, 3> p = m.min_finest;
        if (kSlotQuadrant[smallest][0] == 0) p[u] += size;
        if (kSlotQuadrant[smallest][1] == 0) p[v] += size;
        MinimalEdge edge;
        edge.axis = axis;
        for (int a = 0; a < 3; ++a)
            edge.begin_finest[a] = static_cast<std::uint32_t>(p[a]);
        edge.length_finest = static_cast<std::uint32_t>(size);
        edge.level = m.level;
        for (int s = 0; s < 4; ++s)
            if (n[s].kind == Node::Kind::Leaf)
                edge.leaves[s] = LeafId{n[s].range.begin};
        (*on_edge_)(edge);
    }

    void report_face(const Node& n0, const Node& n1, int axis) {
        if (on_face_ == nullptr) return;
        if (n0.kind != Node::Kind::Leaf && n1.kind != Node::Kind::Leaf) return;
        const bool low_is_smaller = n0.level >= n1.level;
        const Node& m = low_is_smaller ? n0 : n1;
        const std::int64_t size = size_of(m);
        std::array<std::int64_t, 3> p = m.min_finest;
        if (low_is_smaller) p[axis] += size;
        MinimalFace face;
        face.axis = axis;
        for (int a = 0; a < 3; ++a)
            face.min_finest[a] = static_cast<std::uint32_t>(p[a]);
        face.size_finest = static_cast<std::uint32_t>(size);
        face.level = m.level;
        if (n0.kind == Node::Kind::Leaf)
            face.leaves[0] = LeafId{n0.range.begin};
        if (n1.kind == Node::Kind::Leaf)
            face.leaves[1] = LeafId{n1.range.begin};
        (*on_face_)(face);
    }

    const Octree& tree_;
    int depth_;
    const MinimalEdgeVisitor* on_edge_;
    const MinimalFaceVisitor* on_face_;
};

}  // namespace

void for_each_minimal_edge(const Octree& tree,
                           const MinimalEdgeVisitor& visit) {
    Traversal(tree, &visit, nullptr).run();
}

void for_each_minimal_face(const Octree& tree,
                           const MinimalFaceVisitor& visit) {
    Traversal(tree, nullptr, &visit).run();
}

std::vector<MinimalEdge> minimal_edges(const Octree& tree) {
    std::vector<MinimalEdge> out;
    for_each_minimal_edge(tree,
                          [&](const MinimalEdge& e) { out.push_back(e); });
    return out;
}

std::vector<MinimalFace> minimal_faces(const Octree& tree) {
    std::vector<MinimalFace> out;
    for_each_minimal_face(tree,
                          [&](const MinimalFace& f) { out.push_back(f); });
    return out;
}

}  // namespace isoray::octree
