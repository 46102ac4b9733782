// Rotational periodicity of a sector (the valve's 45 deg sector, issue 16): a crystal, or an
// agglomerate as a whole, whose centre of mass leaves the sector through one seam re-enters
// through the other, rotated by the sector angle about the axis (position, velocity, spin and
// orientation), the fluid's cyclic seams' DEM counterpart. YADE's periodic cell is a
// translational box only.
#pragma once

#include <core/Body.hpp>
#include <core/GlobalEngine.hpp>

namespace yade {

class SectorSeams : public GlobalEngine {
public:
	void action() override;
	//- Rotation by `a` radians about the axis.
	Quaternionr rotation(Real a) const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(SectorSeams, GlobalEngine,
		"Rotational periodicity of the sector 0 <= theta < angle about an axis (theta measured from seam0, the "
		"direction `seam0` perpendicular to the axis, counterclockwise about `axis`). At every step each dynamic "
		"sphere, or agglomerate of the CaptureEngine `capture` (moved as one body about its centre of mass), whose "
		"centre of mass is outside the sector is rotated about the axis by whole sector angles back into it (one "
		"turn, -angle or +angle, for a seam crossing; more for a body placed outside, e.g. by an injector over the "
		"whole ring at the sector's share of the rate, which the 8-fold symmetry makes equivalent): position, velocity, angular velocity and orientation, so speed, distance from the axis, height and the "
		"angular momentum about the axis are unchanged. Contacts across a seam (a crystal near one seam meeting one "
		"near the other) are not made: a crystal feels neither the wall nor the crystals beyond a seam until it "
		"crosses it (images of the crystals within range of a seam are not built yet).",
		((Vector3r, axisPoint, Vector3r::Zero(), , "A point of the axis [m]."))
		((Vector3r, axis, Vector3r::UnitZ(), , "Direction of the axis (normalised on use)."))
		((Vector3r, seam0, Vector3r::UnitX(), , "Direction of seam0 (theta = 0), perpendicular to the axis."))
		((Real, angle, M_PI / 4, , "Sector angle [rad], in (0, pi]."))
		((shared_ptr<Engine>, capture, , , "CaptureEngine whose agglomerates cross as a whole (optional)."))
		((shared_ptr<Engine>, coupling, , , "FoamCoupling (optional): the fluid force held since the last exchange (permanent force and torque) and the relaxed drag's fluid velocity turn with a crossing body, so it is not driven in the old frame until the next exchange."))
		((long, nCrossed, 0, , "Bodies (crystals, or agglomerates) moved across a seam so far; set on resume."))
		((Real, massCrossed, 0, , "Their mass [kg]; set on resume."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(SectorSeams);

} // namespace yade
