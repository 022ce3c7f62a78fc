//! What an output channel measures: the one list of channel kinds, which the generated code,
//! the interpreter and the runtime share (the runtime re-exports it). This file uses nothing
//! else of the crate, so a generated module type-checks against it alone.

/// What an output channel measures, which gives its unit; the generated code and the
/// interpreter both carry it, so the runtime never tells a channel's kind by its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ChannelKind {
    /// An angle or a rotation, deg.
    Angle,
    /// An angular acceleration, rad/s².
    AngularAcceleration,
    /// A moment, N·m.
    Moment,
    /// A force, N.
    Force,
    /// A position or a displacement, m.
    Length,
    /// A linear velocity, m/s.
    Velocity,
    /// A linear acceleration, m/s².
    Acceleration,
    /// A 0/1 flag (unit 1): never filtered, never differentiated.
    Flag,
    /// A fraction in [0, 1] (unit 1), such as a muscle's activation or excitation: filtered
    /// and differentiated as any quantity.
    Fraction,
}

impl ChannelKind {
    /// Every kind, in the order of the enum.
    pub const ALL: [ChannelKind; 9] = [
        ChannelKind::Angle,
        ChannelKind::AngularAcceleration,
        ChannelKind::Moment,
        ChannelKind::Force,
        ChannelKind::Length,
        ChannelKind::Velocity,
        ChannelKind::Acceleration,
        ChannelKind::Flag,
        ChannelKind::Fraction,
    ];

    /// The unit of a channel of this kind, as `channels.csv` writes it (`N*m`, `1`).
    pub fn unit(self) -> &'static str {
        match self {
            ChannelKind::Angle => "deg",
            ChannelKind::AngularAcceleration => "rad/s^2",
            ChannelKind::Moment => "N*m",
            ChannelKind::Force => "N",
            ChannelKind::Length => "m",
            ChannelKind::Velocity => "m/s",
            ChannelKind::Acceleration => "m/s^2",
            ChannelKind::Flag => "1",
            ChannelKind::Fraction => "1",
        }
    }

    /// The variant's name, as the generated code spells it (`Angle`).
    pub fn variant(self) -> &'static str {
        match self {
            ChannelKind::Angle => "Angle",
            ChannelKind::AngularAcceleration => "AngularAcceleration",
            ChannelKind::Moment => "Moment",
            ChannelKind::Force => "Force",
            ChannelKind::Length => "Length",
            ChannelKind::Velocity => "Velocity",
            ChannelKind::Acceleration => "Acceleration",
            ChannelKind::Flag => "Flag",
            ChannelKind::Fraction => "Fraction",
        }
    }
}
