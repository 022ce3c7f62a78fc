//! The product's channels as ISO/TS 13499 (ISO-MME) channels: their codes, units and the
//! sign flips from the product's frame to SAE J211.
//!
//! The codes follow the channel code lists of ISO/TS 13499 RED B 1.6.2, as the `pyisomme`
//! package ships them (`channel_codes.xml`): test object `S` (sled) and position `1` (front
//! left) for the occupant and the seat, `0` for the sled itself; main locations `HEAD`,
//! `NECK` (fine location `UP` upper, `LO` lower), `THSP` (thoracic spine, fine location `01`:
//! T1), `HERE` (head restraint) and `SLED`; fine location 3 `VH`, "50th Percentile Human
//! Male" of the list's human models, for the model's own channels (a mathematical model of
//! a person, not a dummy: the dummies' codes, BioRID `BR` among them, would claim hardware
//! it is not; the list's human models are `V6`, `VA`, `VF`, `VH` and `VM`, and an adult
//! male of the model's head mass is nearest `VH`), `00` for the sled and the head restraint;
//! filter class `0`, unfiltered, since no channel is filtered.
//!
//! SAE J211 axes are +X forward, +Y to the occupant's right, +Z down, rotations right-handed
//! about them. The product's vehicle frame has x forward and y up; facing +x with y up, the
//! right is x × y. So X = x, Y = x × y and Z = −y, and a forward (positive) rotation in the
//! x–y plane is a negative rotation about Y (the test below derives each sign from these
//! vectors).

use whiplash_spec::Model;

use super::Curve;
use super::units::{Unit, si_unit};
use crate::equations::roles::NECK_LOADS;
use crate::measured::MeasuredError;
use crate::simulate::Simulation;

/// The frame an ISO channel's components are taken in, with SAE J211 axes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Frame {
    /// The frame of the named link, as a load cell in the neck measures: x along the link's
    /// anterior normal, y to the occupant's right, z down along the link (from its upper end
    /// towards its pivot).
    Link(String),
    /// The vehicle frame: x forward, y to the occupant's right, z down.
    Vehicle,
}

impl Frame {
    /// The `Reference system` an ISO-MME channel file states: `local` for a link's frame,
    /// `vehicle` for the vehicle frame.
    pub fn reference_system(&self) -> &'static str {
        match self {
            Frame::Link(_) => "local",
            Frame::Vehicle => "vehicle",
        }
    }
}

/// One product channel as an ISO-MME channel.
#[derive(Clone, Debug, PartialEq)]
pub struct IsoChannel {
    /// The ISO/TS 13499 channel code, 16 characters (`S1NECKUP00VHMOY0`).
    pub code: String,
    /// The channel's name in the ISO-MME files (`Upper neck moment Y`).
    pub name: String,
    /// The product channel (`docs/outputs.md`): `moment_oc`.
    pub product: String,
    /// Whether the crash pulse a_v (channel `pulse`, m/s²) is added to the product channel:
    /// the product's linear accelerations are relative to the vehicle, an accelerometer's
    /// to the ground.
    pub plus_pulse: bool,
    /// The unit of the ISO-MME values (`m/(s*s)`, `rad/(s*s)`, `N`, `Nm`).
    pub unit: String,
    /// The SI value of one `unit`: 1 for an SI unit, 9.81 for `g`, 1000 for `kN`.
    pub scale: f64,
    /// +1 or −1: the SAE J211 value is `sign` times the product's.
    pub sign: f64,
    /// The frame the ISO value is taken in.
    pub frame: Frame,
}

impl IsoChannel {
    /// The product quantity the channel holds: `moment_oc`, or `t1_ax + pulse`.
    pub fn quantity(&self) -> String {
        if self.plus_pulse {
            format!("{} + pulse", self.product)
        } else {
            self.product.clone()
        }
    }

    /// The ISO-MME value, in `unit` with the SAE J211 sign, of the quantity's SI value.
    pub fn iso_value(&self, si: f64) -> f64 {
        self.sign * si / self.scale
    }

    /// A curve read from ISO-MME data (SI, SAE J211 signs) with the product's signs, to
    /// compare with the quantity; named by the quantity.
    pub fn to_product(&self, measured: &Curve) -> Curve {
        Curve {
            name: self.quantity(),
            unit: measured.unit.clone(),
            t: measured.t.clone(),
            values: measured.values.iter().map(|v| self.sign * v).collect(),
            source: measured.source.clone(),
        }
    }

    /// The channel with the ISO filter class of `cfc` (`A` CFC 1000, `B` 600, `C` 180, `D`
    /// 60) as its code's last character; `None` keeps `0`, unfiltered.
    pub fn with_cfc(mut self, cfc: Option<u32>) -> IsoChannel {
        let class = match cfc {
            Some(1000) => 'A',
            Some(600) => 'B',
            Some(180) => 'C',
            Some(60) => 'D',
            _ => '0',
        };
        if self.code.len() == 16 {
            self.code.replace_range(15..16, &class.to_string());
        }
        self
    }

    /// Whether the ISO code `code` measures what this channel holds: the same location,
    /// physical dimension and direction, whatever its test object, position, dummy (fine
    /// location 3) and filter class; `?` in `code` matches any character.
    pub fn matches(&self, code: &str) -> bool {
        let ours: Vec<char> = self.code.chars().collect();
        let theirs: Vec<char> = code.chars().collect();
        theirs.len() == 16
            && ours.len() == 16
            && (2..15)
                .filter(|i| !(10..12).contains(i))
                .all(|i| theirs[i] == '?' || theirs[i].eq_ignore_ascii_case(&ours[i]))
    }
}

/// The occupant's test object and position: the sled, front left.
const OCCUPANT: &str = "S1";
/// Fine location 3 of the model's channels: the 50th percentile human male (human models).
const HUMAN: &str = "VH";

/// A channel code: test object and position, main location, fine locations 1 and 2, fine
/// location 3, physical dimension and direction; filter class 0 (unfiltered).
fn code(
    object: &str,
    main: &str,
    fine: &str,
    dummy: &str,
    dimension: &str,
    direction: char,
) -> String {
    format!("{object}{main}{fine}{dummy}{dimension}{direction}0")
}

/// A channel in its SI unit (scale 1).
fn si(code: String, name: &str, product: &str, unit: &str, sign: f64, frame: Frame) -> IsoChannel {
    IsoChannel {
        code,
        name: name.to_string(),
        product: product.to_string(),
        plus_pulse: false,
        unit: unit.to_string(),
        scale: 1.0,
        sign,
        frame,
    }
}

/// The three loads of a neck load cell at `pivot`, in the frame of `link` (the link above),
/// with the signs of [`NECK_LOADS`].
fn neck(out: &mut Vec<IsoChannel>, fine: &str, level: &str, pivot: &str, link: &str) {
    let frame = || Frame::Link(link.to_string());
    for load in NECK_LOADS {
        out.push(si(
            code(
                OCCUPANT,
                "NECK",
                fine,
                HUMAN,
                load.dimension,
                load.direction,
            ),
            &format!("{level} {}", load.what),
            &format!("{}_{pivot}", load.quantity),
            load.unit,
            load.sign,
            frame(),
        ));
    }
}

/// The model's channels that ISO-MME codes name, in SI units with SAE J211 signs
/// (`docs/outputs.md`, "ISO-MME export"): the head's angular acceleration about Y and its
/// CG's acceleration along X, the upper neck (OC: the head pivot of [`Model::anatomy`]) and
/// the lower neck (C7-T1: its lower-neck pivot, the top of the lowest link) loads, T1's
/// acceleration along X, the head restraint force and the sled's (the pulse's) acceleration;
/// each where the model has it.
pub fn iso_channels(model: &Model) -> Vec<IsoChannel> {
    let mut out = Vec::new();
    let anatomy = model.anatomy();
    if let Some(anatomy) = &anatomy {
        let link = anatomy.head_pivot;
        let head_link = &model.links[link].name;
        out.push(si(
            code(OCCUPANT, "HEAD", "0000", HUMAN, "AA", 'Y'),
            "Head angular acceleration Y",
            "head_ang_acc",
            "rad/(s*s)",
            -1.0,
            Frame::Link(head_link.clone()),
        ));
        out.push(IsoChannel {
            plus_pulse: true,
            ..si(
                code(OCCUPANT, "HEAD", "0000", HUMAN, "AC", 'X'),
                "Head CG acceleration X",
                "head_cg_ax",
                "m/(s*s)",
                1.0,
                Frame::Vehicle,
            )
        });
        neck(
            &mut out,
            "UP00",
            "Upper neck",
            &model.pivots[link].name,
            head_link,
        );
    }
    // The lower neck lies below the upper one: not when the head sits on link 0 or 1.
    if let Some(lower) = anatomy.as_ref().and_then(|a| a.lower_neck_pivot) {
        let (pivot, link) = (&model.pivots[lower].name, &model.links[lower].name);
        neck(&mut out, "LO00", "Lower neck", pivot, link);
    }
    out.push(IsoChannel {
        plus_pulse: true,
        ..si(
            code(OCCUPANT, "THSP", "0100", HUMAN, "AC", 'X'),
            "T1 acceleration X",
            "t1_ax",
            "m/(s*s)",
            1.0,
            Frame::Vehicle,
        )
    });
    if model.head_restraint.is_some() {
        out.push(si(
            code(OCCUPANT, "HERE", "0000", "00", "FO", 'X'),
            "Head restraint force X on the head",
            "hr_force",
            "N",
            1.0,
            Frame::Vehicle,
        ));
    }
    out.push(si(
        code("S0", "SLED", "0000", "00", "AC", 'X'),
        "Sled acceleration X",
        "pulse",
        "m/(s*s)",
        1.0,
        Frame::Vehicle,
    ));
    out
}

/// The curves of `channels` from a simulation, in SI units with the product's signs (the
/// pulse added where a channel says so), ready for [`super::write_iso_mme`].
pub fn simulation_curves(
    simulation: &Simulation,
    channels: &[IsoChannel],
) -> Result<Vec<(IsoChannel, Curve)>, MeasuredError> {
    let column = |name: &str| -> Result<(Vec<f64>, String), MeasuredError> {
        let missing = || MeasuredError::MissingChannel {
            channel: name.to_string(),
        };
        let i = simulation
            .channels
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(missing)?;
        let unit = Unit::read(&simulation.channels[i].unit, None).map_err(|_| missing())?;
        // Through the shortest text that reads back, so the conversion to SI is exact.
        let values = simulation.columns[i]
            .iter()
            .map(|v| unit.value(&crate::base::number(*v)).unwrap_or(f64::NAN))
            .collect();
        Ok((values, si_unit(unit.dimension)))
    };
    channels
        .iter()
        .map(|channel| {
            let (mut values, unit) = column(&channel.product)?;
            if channel.plus_pulse {
                let (pulse, _) = column("pulse")?;
                values.iter_mut().zip(pulse).for_each(|(v, a)| *v += a);
            }
            let curve = Curve {
                name: channel.quantity(),
                unit,
                t: simulation.t.clone(),
                values,
                source: format!("simulation channel `{}`", channel.quantity()),
            };
            Ok((channel.clone(), curve))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    type V = [f64; 3];

    fn cross(a: V, b: V) -> V {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    fn dot(a: V, b: V) -> f64 {
        a.iter().zip(b).map(|(a, b)| a * b).sum()
    }

    fn scaled(a: V, k: f64) -> V {
        a.map(|a| a * k)
    }

    fn default_model() -> Model {
        let compiled = crate::equations::registry::find("four-segment").unwrap();
        crate::equations::compiled_model(compiled).unwrap()
    }

    #[test]
    fn the_default_model_has_these_channels() {
        let channels = iso_channels(&default_model());
        let rows: Vec<(&str, String, &str, f64)> = channels
            .iter()
            .map(|c| (c.code.as_str(), c.quantity(), c.unit.as_str(), c.sign))
            .collect();
        let expected = [
            ("S1HEAD0000VHAAY0", "head_ang_acc", "rad/(s*s)", -1.0),
            ("S1HEAD0000VHACX0", "head_cg_ax + pulse", "m/(s*s)", 1.0),
            ("S1NECKUP00VHFOX0", "shear_oc", "N", 1.0),
            ("S1NECKUP00VHFOZ0", "axial_oc", "N", 1.0),
            ("S1NECKUP00VHMOY0", "moment_oc", "Nm", 1.0),
            ("S1NECKLO00VHFOX0", "shear_c7_t1", "N", 1.0),
            ("S1NECKLO00VHFOZ0", "axial_c7_t1", "N", 1.0),
            ("S1NECKLO00VHMOY0", "moment_c7_t1", "Nm", 1.0),
            ("S1THSP0100VHACX0", "t1_ax + pulse", "m/(s*s)", 1.0),
            ("S1HERE000000FOX0", "hr_force", "N", 1.0),
            ("S0SLED000000ACX0", "pulse", "m/(s*s)", 1.0),
        ];
        assert_eq!(rows.len(), expected.len());
        for (row, (code, quantity, unit, sign)) in rows.iter().zip(expected) {
            assert_eq!(*row, (code, quantity.to_string(), unit, sign));
        }
        let frames: Vec<&Frame> = channels.iter().map(|c| &c.frame).collect();
        let oc_head = Frame::Link("oc_head".into());
        let lower = Frame::Link("lower_cervical".into());
        assert_eq!(frames[0], &oc_head);
        assert_eq!(frames[2..5], [&oc_head, &oc_head, &oc_head]);
        assert_eq!(frames[5..8], [&lower, &lower, &lower]);
    }

    #[test]
    fn a_filtered_channel_carries_its_class_in_its_code() {
        let head = iso_channels(&default_model()).remove(0);
        let codes: Vec<String> = [None, Some(1000), Some(600), Some(180), Some(60)]
            .into_iter()
            .map(|cfc| head.clone().with_cfc(cfc).code)
            .collect();
        assert_eq!(
            codes,
            [
                "S1HEAD0000VHAAY0",
                "S1HEAD0000VHAAYA",
                "S1HEAD0000VHAAYB",
                "S1HEAD0000VHAAYC",
                "S1HEAD0000VHAAYD"
            ]
        );
        // A filtered code still matches the channel's reference codes.
        assert!(head.matches(&codes[4]));
    }

    /// Each sign derived from the frames as vectors, for a sample posture, rate and load,
    /// and compared with the table's.
    #[test]
    fn the_signs_follow_from_the_frames() {
        // Facing north with up up, east is on the right: north × up = east (east-north-up).
        assert_eq!(cross([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]), [1.0, 0.0, 0.0]);
        // The product's vehicle frame: x forward, y up; the right is x × y.
        let (x, y) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let (big_x, big_y) = (x, cross(x, y));
        let big_z = cross(big_x, big_y);
        assert_eq!(big_z, scaled(y, -1.0), "J211 Z is down");

        let (theta, theta_rate) = (0.6_f64, 2.5);
        let e = [theta.sin(), theta.cos(), 0.0]; // along the link, upward
        let n = [theta.cos(), -theta.sin(), 0.0]; // its anterior normal
        // A forward turn: d e / dt = ω × e, so ω = e × de/dt (ω is normal to e).
        let omega = cross(e, scaled(n, theta_rate));
        let rotation_sign = dot(omega, big_y) / theta_rate;
        assert!((rotation_sign + 1.0).abs() < 1e-12, "{rotation_sign}");
        // τ turns the part above forward; the moment on the part above about Y is τ·ω̂ · Y,
        // and `moment_<pivot>` is −τ.
        let tau = 3.0;
        let forward = scaled(omega, 1.0 / theta_rate);
        let moment_sign = dot(scaled(forward, tau), big_y) / -tau;
        // The link's J211 frame: x its anterior normal, z down along it; y then is the right.
        let (local_x, local_z) = (n, scaled(e, -1.0));
        assert_eq!(cross(local_z, local_x).map(|c| c.round()), big_y);
        // F of the part below on the part above; shear = F·n, axial = −F·e (docs/outputs.md).
        let f = [120.0, -45.0, 0.0];
        let (shear, axial) = (dot(f, n), -dot(f, e));
        let shear_sign = dot(f, local_x) / shear;
        let axial_sign = dot(f, local_z) / axial;
        // Vehicle-frame x components (accelerations, the head restraint force, the pulse).
        let x_sign = dot(f, big_x) / f[0];

        for channel in iso_channels(&default_model()) {
            let derived = match (&channel.code[12..15], &channel.frame) {
                ("AAY", _) => rotation_sign,
                ("MOY", Frame::Link(_)) => moment_sign,
                ("FOX", Frame::Link(_)) => shear_sign,
                ("FOZ", Frame::Link(_)) => axial_sign,
                ("ACX" | "FOX", Frame::Vehicle) => x_sign,
                other => panic!("{}: no derivation for {other:?}", channel.code),
            };
            assert!(
                (channel.sign - derived).abs() < 1e-12,
                "{}: table {} derived {derived}",
                channel.code,
                channel.sign
            );
        }
    }

    #[test]
    fn codes_match_whatever_the_test_object_dummy_and_filter() {
        let channels = iso_channels(&default_model());
        let moment = channels.iter().find(|c| c.product == "moment_oc").unwrap();
        assert!(moment.matches("S1NECKUP00BRMOYB"));
        assert!(moment.matches("11NECKUP00H3MOYA"));
        assert!(moment.matches("??NECKUP00??MOY?"));
        assert!(!moment.matches("S1NECKLO00VHMOY0"));
        assert!(!moment.matches("S1NECKUP00VHMOX0"));
        assert!(!moment.matches("S1NECKUP00VHFOY0"));
        assert!(!moment.matches("S1NECKUP00VHMOY"));
        let measured = Curve {
            name: "S1HEAD0000BRAAYA".into(),
            unit: "rad/s^2".into(),
            t: vec![0.0, 0.001],
            values: vec![100.0, -50.0],
            source: "test.001".into(),
        };
        let head = &channels[0];
        let product = head.to_product(&measured);
        assert_eq!(product.name, "head_ang_acc");
        assert_eq!(product.values, [-100.0, 50.0]);
        assert_eq!(head.iso_value(-100.0), 100.0);
    }

    #[test]
    fn a_model_without_head_or_restraint_has_fewer_channels() {
        let mut model = default_model();
        model.head_restraint = None;
        model.bodies[0].name = "skull".into();
        let codes: Vec<String> = iso_channels(&model).into_iter().map(|c| c.code).collect();
        // without a head the model has no neck (`Model::anatomy`): neither neck is exported
        assert_eq!(codes, ["S1THSP0100VHACX0", "S0SLED000000ACX0"]);
        // the head on the second link: no lower neck below the upper one
        let mut model = default_model();
        model.bodies[0].link = 1;
        let codes: Vec<String> = iso_channels(&model).into_iter().map(|c| c.code).collect();
        assert!(codes.iter().any(|c| c == "S1NECKUP00VHFOX0"), "{codes:?}");
        assert!(
            !codes.iter().any(|c| c.starts_with("S1NECKLO")),
            "{codes:?}"
        );
    }
}
