/*  Run-time selectable particle volume fraction alpha_p from the particles of one exchange
    (couplingProperties: voidFraction { model <type>; <coeffs> }). The total particle volume
    in the fluid is conserved: nothing is put outside the mesh.
*/
#ifndef voidFractionModel_H
#define voidFractionModel_H

#include "fvCFD.H"
#include "runTimeSelectionTables.H"

namespace Foam
{

class particleCloud;

class voidFractionModel
{
protected:
    const particleCloud& cloud_;
    const dictionary dict_;

    //- Particle volume of each located particle in its own cell, divided by the cell volume.
    void depositInHostCells(volScalarField& alphap) const;

public:
    TypeName("voidFractionModel");

    declareRunTimeSelectionTable
    (
        autoPtr, voidFractionModel, dictionary,
        (const particleCloud& cloud, const dictionary& dict),
        (cloud, dict)
    );

    voidFractionModel(const particleCloud& cloud, const dictionary& dict) : cloud_(cloud), dict_(dict) {}
    virtual ~voidFractionModel() = default;

    static autoPtr<voidFractionModel> New(const particleCloud& cloud, const dictionary& dict);

    //- Fills alphap (particle volume fraction, before any floor of alpha_f).
    virtual void compute(volScalarField& alphap) const = 0;
};


//- All of a particle's volume in the cell holding its centre.
class centreCell : public voidFractionModel
{
public:
    TypeName("centreCell");
    centreCell(const particleCloud& cloud, const dictionary& dict) : voidFractionModel(cloud, dict) {}
    void compute(volScalarField& alphap) const override;
};


/*  Host-cell deposit smoothed by one implicit diffusion step, (1 - div(D grad)) alpha_p = alpha_host,
    D = b^2/2 with b = max(widthFactor * (V_cell)^(1/3), width): in a uniform region this kernel has
    standard deviation b per axis, so the width follows each cell's own size, but never below
    `width` [m] (default 0), the averaging scale kept when the mesh is refined below it.
    Zero-gradient boundaries make the wall flux zero: the integral of alpha_p is conserved and no
    volume leaves the fluid. Being a field equation it is the same serial and decomposed (to the
    tolerance of solver "alphap"). The momentum exchange stays in the host cells: spreading the
    implicit drag coefficient of a dense layer with this unbounded kernel blocks the free core
    next to it (measured: a lined tube's dp x60).
*/
class diffusionKernel : public voidFractionModel
{
    const scalar widthFactor_;
    const scalar width_;  // smallest bandwidth b [m]: the averaging scale of the closures, kept as cells shrink
    volScalarField D_;   // b^2/2 per cell [m2]

public:
    TypeName("diffusionKernel");
    diffusionKernel(const particleCloud& cloud, const dictionary& dict);
    void compute(volScalarField& alphap) const override;
};

} // End namespace Foam

#endif
