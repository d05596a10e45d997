//! The plan runs' rig: the compiled table acts on rapier2d through it.

use super::{describe, matches, PLAN_TOLERANCE_DEG};
use crate::simulate::RigFailure;
use crate::tray::mechanics::{gravity, Pose, Tray, WALLS};
use crate::tray::placement::Placement;
use crate::tray::servos::Servos;
use crate::tray::TrayTask;
use gwn_physics::tray::{tilt_through, PartPose, TiltParams, TraySetup};
use gwn_runtime::{Action, Rig, Sensor};

/// Nature is rapier2d: tilts are simulated, beams read the simulated pose.
pub(super) struct PhysicsRig<'a> {
    pub(super) setup: TraySetup,
    pub(super) params: TiltParams,
    /// How far off (radians) each tilt in turn goes, in azimuth and in
    /// magnitude.
    pub(super) offsets: Vec<[f64; 2]>,
    pub(super) servos: Servos,
    pub(super) task: &'a TrayTask,
    pub(super) tray: &'a Tray,
    /// Each beam's true distance from its wall in this run.
    pub(super) beams: Vec<f64>,
    /// A beam the plan may move, and where within a place's interval a
    /// move leaves it (a fraction of the interval, drawn per run).
    pub(super) moved: Option<(&'a Placement, f64)>,
    pub(super) pose: PartPose,
    /// The model pose the part is in, while it follows the model.
    pub(super) at: Option<Pose>,
    pub(super) touching: [bool; 4],
    pub(super) unsettled: bool,
    pub(super) tilts: usize,
    /// The first tilt whose physical end the model did not predict.
    pub(super) diverged: Option<String>,
}

impl PhysicsRig<'_> {
    /// Moves the beam to the place whose midpoint `distance_mm` is: it
    /// lands anywhere in that place's interval.
    fn move_beam(&mut self, beam: u16, distance_mm: f32) -> Result<(), RigFailure> {
        let place = self.moved.and_then(|(p, f)| {
            let k = (0..p.places.len()).find(|k| p.distance(*k) as f32 == distance_mm)?;
            (usize::from(beam) == p.beam).then(|| (p.places[k], f))
        });
        let Some(([lo, hi], f)) = place else {
            return Err(RigFailure(format!(
                "beam {beam} cannot be moved to {distance_mm} mm: the task lists no such place"
            )));
        };
        self.beams[usize::from(beam)] = lo + f * (hi - lo);
        Ok(())
    }

    /// Follows the part through the model, and notes the first tilt that
    /// leaves it: that is where a failed run went wrong.
    fn follow(&mut self, psi: f64) {
        self.tilts += 1;
        let Some(from) = self.at.take() else {
            return;
        };
        let predicted = self.tray.tilt(from, gravity(psi));
        let end = predicted.as_ref().ok().and_then(|ps| {
            ps.iter()
                .copied()
                .find(|p| matches(self.tray, self.touching, &self.pose, p, PLAN_TOLERANCE_DEG))
        });
        if end.is_some() {
            self.at = end;
            return;
        }
        let walls: Vec<&str> = WALLS
            .into_iter()
            .filter(|w| self.touching[w.index()])
            .map(|w| w.name())
            .collect();
        let model = match &predicted {
            Ok(ps) => ps.iter().map(describe).collect::<Vec<_>>().join(", "),
            Err(c) => format!("{c:?}"),
        };
        self.diverged = Some(format!(
            "tilt {} ({:.2}°) from {}: physics {:.2}° touching [{}], model {{{}}}",
            self.tilts,
            psi.to_degrees(),
            describe(&from),
            self.pose.theta.rem_euclid(self.tray.period).to_degrees(),
            walls.join(" "),
            model
        ));
    }
}

impl Rig for PhysicsRig<'_> {
    type Error = RigFailure;

    fn act(&mut self, action: Action) -> Result<(), RigFailure> {
        let azimuth = match action {
            Action::Tilt { azimuth } => azimuth,
            Action::MoveBeam { beam, distance_mm } => return self.move_beam(beam, distance_mm),
            _ => return Err(RigFailure(format!("{action:?} is not a tilt"))),
        };
        let [da, dt] = self.offsets[self.tilts % self.offsets.len()];
        let psi = f64::from(azimuth) + da;
        let motion = self.servos.tilt_to(psi, self.servos.tilt + dt);
        let r = motion.run(|g| tilt_through(&self.setup, self.pose, g, &self.params));
        self.pose = r.pose;
        self.touching = r.touching;
        self.unsettled |= !r.settled;
        self.follow(psi);
        Ok(())
    }

    fn sense(&mut self, sensor: Sensor) -> Result<i32, RigFailure> {
        let Sensor::Beam { index } = sensor else {
            return Err(RigFailure(format!("{sensor:?} is not a beam")));
        };
        let k = usize::from(index);
        let (b, d) = self
            .task
            .beams
            .get(k)
            .zip(self.beams.get(k))
            .ok_or_else(|| RigFailure(format!("beam {k} is not in the task")))?;
        let out = b.wall.out();
        let c = crate::part::geometry::Vec2::new(self.pose.center[0], self.pose.center[1]);
        let gaps: Vec<f64> = self
            .tray
            .points(self.pose.theta)
            .iter()
            .map(|p| self.tray.offset(b.wall) - (c + p).dot(&out))
            .collect();
        let near = gaps.iter().copied().fold(f64::MAX, f64::min);
        let far = gaps.iter().copied().fold(f64::MIN, f64::max);
        Ok(i32::from(!(near <= *d && *d <= far)))
    }

    fn safe_state(&mut self) -> Result<(), RigFailure> {
        Ok(())
    }
}
