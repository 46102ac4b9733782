// Momentum (kinematic): d(af U)/dt + div(af phi U) - div(af nuEff grad U) = -af grad p + S/rho,
// with S = -Kimp U + Sexp from the particles (implicit part of drag in the matrix), and the
// deposit's resistance when it is a wall layer (implicit).
fvVectorMatrix UEqn
(
    fvm::ddt(alphaf, U) + fvm::div(alphaPhi, U)
  - fvm::Sp(fvc::ddt(alphaf) + fvc::div(alphaPhi), U)
  + turbulence->divDevRhoReff(U)
 ==
    cloud.Sexplicit()/rhoF
  - fvm::Sp(cloud.Kimplicit()/rhoF, U)
);

if (cloud.layer()) UEqn += fvm::Sp(cloud.layer()->K()/rhoF, U);

UEqn.relax();

if (pimple.momentumPredictor())
{
    solve(UEqn == -alphaf*fvc::grad(p));
}
