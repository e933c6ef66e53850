// RiSubdivisionMesh "catmull-clark", evaluated on its limit surface with OpenSubdiv: the mesh is
// refined adaptively around extraordinary vertices and creases, and every Ptex face (a quad
// face, or each quad sub-face of another face) is one parametric patch evaluated exactly
// through OpenSubdiv's patch table, with Gregory end caps at the isolation limit. The normal is
// that of the limit surface, dPdu x dPdv, and faces keep their vertex order's orientation as
// polygons do. Colour and opacity come from the attributes. Faces are diced each at its own
// rate, so where an opaque mesh's faces meet, each evaluates a thin strip of its neighbour past
// their shared edge (ParametricSurface::continuesPast) and its grids reach over it, as pieces of
// one face do at their seams: the chords of one side along a curved edge leave no cracks.
//
// Tags: "interpolateboundary" ([0 0], or one integer: 0 none, 1 edges and corners (the default
// when the tag is given), 2 edges only), "crease" (a chain of vertices, one sharpness or one per
// edge), "corner" (vertices, one sharpness or one each) and "hole" (faces). Other tags are
// ignored with a warning. Without "interpolateboundary" the faces at the boundary are not
// drawn, as in RenderMan.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "reyes/attributes.h"
#include "reyes/parametric_surface.h"
#include "reyes/rib/renderer_interface.h"  // rib::SubdivisionTags
#include "shading/transform.h"

namespace reyes {

// `P` is vertex class, 3 floats per point, one point per vertex index up to the largest.
SurfaceBuild makeSubdivisionMesh(std::string_view scheme, std::span<const int> nvertices,
                                 std::span<const int> vertices, const rib::SubdivisionTags& tags,
                                 std::span<const float> P, const shading::Matrix4& objectToCamera,
                                 std::shared_ptr<const Attributes> attributes, uint64_t key);

}  // namespace reyes
