/*  wallLayer: the deposit seen by the fluid as a porous layer on the wall, independent of the
    mesh's cell size (couplingProperties: deposit { model wallLayer; porosity <eps>; }).

    Each deposit crystal's volume goes to the wall faces around the point below it (its centre
    projected along the nearest-wall normal), by a Gaussian of std dev `smoothing` (default 1)
    crystal diameters. Per wall face the layer's thickness h solves
        V = A h (1 - kappa h / 2) (1 - eps),
    kappa the wall's mean curvature (1/R inside a tube of radius R, from the patch's point
    normals), eps the layer's porosity. The fluid then sees, through the level set
    phi = y - h (y the cell centre's distance to the plane of its nearest wall face, whose
    thickness is h):
      - cells inside the layer (phi <= 0): Darcy's resistance mu/K, K = Kozeny-Carman's
        eps^3 d^2 / (180 (1 - eps)^2) at the crystals' volume-mean diameter d;
      - a fluid cell P next to the layer (a face to a cell or wall with phi <= 0): the shear on
        that face is mu u_P / delta instead of the Laplacian's mu u_P / |d_PN|, delta the
        distance from P to the layer's surface (linear in phi) plus sqrt(K), the slip length of
        the Brinkman boundary layer. The difference is added as an implicit drag in P.
    So a layer thinner than a cell narrows the tube as it would when resolved. The laminar
    viscosity is used (the layer correction is for a viscous sublayer).
*/
#ifndef wallLayer_H
#define wallLayer_H

#include "fvCFD.H"
#include "indexedOctree.H"
#include "treeDataPoint.H"

namespace Foam
{

class wallLayer
{
    const fvMesh& mesh_;
    const scalar porosity_;
    const scalar smoothing_;   // kernel std dev over the crystal diameter
    const scalar mu_;    // dynamic viscosity [Pa s]

    // the wall faces of all ranks, in rank order
    pointField faceC_;
    vectorField faceN_;   // unit normals out of the fluid
    scalarField faceA_, faceKappa_;
    autoPtr<indexedOctree<treeDataPoint>> tree_;
    labelList cellFace_;   // nearest (global) wall face of each local cell
    scalarField yc_;       // distance of each cell centre to the plane of that face
    labelList wallFace_;   // global index of each local wall-patch face, by mesh face - nInternalFaces

    scalarField h_, sqrtK_;   // per global wall face
    scalar volume_ = 0;       // crystal volume held by the layer (all ranks)
    volScalarField thickness_;   // h of each cell's wall face (written for ParaView)
    volScalarField K_;           // implicit resistance per unit volume [kg/m3/s]

    // each crystal's share of V and Vd per wall face, by id, with the place it was computed for:
    // a crystal at the same place keeps it (a rewrite adds a few crystals; searching the faces of
    // all of them again made each update cost O(deposit))
    Map<label> slot_;
    DynamicList<point> sharePos_;
    DynamicList<scalar> shareD_;
    DynamicList<labelList> shareFaces_;
    DynamicList<scalarField> shareV_, shareVd_;
    scalarField Vloc_, Vdloc_;   // this rank's crystal volume (and volume x d) per global wall face

    //- A crystal's share of V and Vd: the wall faces and the volume (x d) it gives each.
    void share(const point& p, scalar d, labelList& faces, scalarField& v, scalarField& vd) const;
    //- The layer (thickness, resistance) from Vloc_, Vdloc_. Collective.
    void rebuild();

    //- The wall face whose centre is nearest to p, the foot xw of p on its plane and the
    //  distance y to it: exact for a faceted wall away from its edges and corners.
    label below(const point& p, point& xw, scalar& y) const;

public:
    wallLayer(const fvMesh& mesh, const dictionary& dict, scalar mu);

    //- Rebuild the layer from the deposit crystals located on this rank (centre, diameter,
    //  id). Collective.
    void update(const List<point>& pos, const scalarField& d, const labelList& id);

    //- Adds these crystals to the layer (a deposit that only grew since the last update or add):
    //  the same layer as update() with all of them, at the cost of the new ones. Collective.
    void add(const UList<point>& pos, const UList<scalar>& d, const UList<label>& id);

    const volScalarField& K() const { return K_; }
    scalar volume() const { return volume_; }
};

} // End namespace Foam

#endif
