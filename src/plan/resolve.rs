//! Resolving what a plan file names: params by name and kind, arguments, preconditions, and the merge of an `extends` chain.
//!
//! [`Ctx`] holds the merged params of a chain with the file each came
//! from; every lookup that fails is an error at the place in the file that
//! asked, naming who needs the param and the nearest known name.

use indexmap::IndexMap;

use super::files::PlanFile;
use super::logic::{Atom, Cond};
use super::spec::{Arg, CondSpec, Quantity};
use super::vocabulary::Kind;
use crate::assets::AssetError;

/// A quantity's kind and its value in run-time units.
pub fn kind_of(q: Quantity) -> (Kind, f64) {
    match q {
        Quantity::Mm(v) => (Kind::Length, v),
        Quantity::Deg(v) => (Kind::Angle, v.to_radians()),
        Quantity::S(v) => (Kind::Time, v),
        Quantity::MmPerS(v) => (Kind::Speed, v),
        Quantity::Count(v) => (Kind::Count, v),
    }
}

/// Why a value of `kind` cannot be used, if it cannot: a length, time or
/// speed below zero means nothing (zero can: it turns a trigger off).
pub fn negative(kind: Kind, v: f64) -> Option<String> {
    let what = match kind {
        Kind::Length => "length",
        Kind::Time => "time",
        Kind::Speed => "speed",
        _ => return None,
    };
    (v < 0.0).then(|| format!("is a negative {what} ({v}); give 0 or more"))
}

/// The params that zero makes meaningless, and why: each is a divisor, a
/// period or a size that nothing fits in.
pub const POSITIVE: [(&str, &str); 4] = [
    ("reach_speed", "time to reach divides by it"),
    ("stale_every", "it is how often an unseen robot is braked"),
    (
        "catch_zone_length",
        "no ball fits in a catch zone of no length",
    ),
    (
        "catch_zone_width",
        "no ball fits in a catch zone of no width",
    ),
];

/// Why a param named `name` cannot be zero, if it cannot and is.
pub fn zero(name: &str, v: f64) -> Option<String> {
    let (_, why) = POSITIVE.iter().find(|(n, _)| *n == name)?;
    (v == 0.0).then(|| format!("is zero, and must be more: {why}"))
}

/// An entry of the merged plan with the file it came from.
pub struct From<'a, T> {
    /// The entry.
    pub value: &'a T,
    /// The file (index into the chain).
    pub file: usize,
}

/// The merged params with their files, and the files.
pub struct Ctx<'a> {
    /// The chain, base first.
    pub files: &'a [PlanFile],
    /// Every param: kind, value in run-time units, file.
    pub params: IndexMap<&'a str, (Kind, f64, usize)>,
    /// The params some part of the plan has asked for, so far.
    pub used: std::cell::RefCell<std::collections::BTreeSet<String>>,
}

impl Ctx<'_> {
    /// An error at an offset of a file.
    pub fn error(&self, file: usize, at: usize, reason: String) -> AssetError {
        self.files[file].source.error(at, reason)
    }

    /// Where `needle` is in a file, from an offset.
    pub fn find(&self, file: usize, needle: &str, from: usize) -> usize {
        self.files[file].source.find(needle, from)
    }

    /// A param by name, of a kind, for `user`.
    pub fn need(
        &self,
        name: &str,
        kind: Kind,
        file: usize,
        at: usize,
        user: &str,
    ) -> Result<f64, AssetError> {
        self.used.borrow_mut().insert(name.to_string());
        match self.params.get(name) {
            Some((k, v, _)) if *k == kind => Ok(*v),
            Some((k, ..)) => Err(self.wrong_unit(file, at, user, name, kind, *k)),
            None => {
                let known: Vec<&str> = self.params.keys().copied().collect();
                let hint = crate::suggest::nearest(name, &known)
                    .map(|n| format!(" (did you mean `{n}`?)"))
                    .unwrap_or_default();
                Err(self.error(
                    file,
                    at,
                    format!(
                        "{user} needs param `{name}`, {}, which is not in `params`{hint}",
                        kind.unit()
                    ),
                ))
            }
        }
    }

    /// `user` needs param `name` as `kind`, but it is `is`: the error at
    /// an offset of a file.
    fn wrong_unit(
        &self,
        file: usize,
        at: usize,
        user: &str,
        name: &str,
        kind: Kind,
        is: Kind,
    ) -> AssetError {
        self.error(
            file,
            at,
            format!(
                "{user} needs param `{name}` as {}, but it is {}",
                kind.unit(),
                is.unit()
            ),
        )
    }

    /// As [`Ctx::need`], for a param whose unit the planner fixes: one of
    /// the wrong unit is an error at the param's own entry, where the
    /// value was written, not at `at`.
    pub fn need_own(
        &self,
        name: &str,
        kind: Kind,
        file: usize,
        at: usize,
        user: &str,
    ) -> Result<f64, AssetError> {
        match self.params.get(name) {
            Some(&(k, _, set)) if k != kind => {
                let entry = self.files[set]
                    .spans
                    .params
                    .get(name)
                    .copied()
                    .unwrap_or(at);
                Err(self.wrong_unit(set, entry, user, name, kind, k))
            }
            _ => self.need(name, kind, file, at, user),
        }
    }

    /// A numeric argument: a value in place, or a param's name.
    pub fn arg(
        &self,
        arg: &Arg,
        kind: Kind,
        file: usize,
        at: usize,
        user: &str,
    ) -> Result<f64, AssetError> {
        match arg {
            Arg::Param(p) => self.need(p, kind, file, at, user),
            Arg::Value(q) => {
                let (k, v) = kind_of(*q);
                if k != kind {
                    return Err(self.error(
                        file,
                        at,
                        format!("{user} takes {}, not {}", kind.unit(), k.unit()),
                    ));
                }
                if !v.is_finite() {
                    return Err(self.error(file, at, format!("{user}: not a number")));
                }
                if let Some(why) = negative(k, v) {
                    return Err(self.error(file, at, format!("{user} {why}")));
                }
                Ok(v)
            }
        }
    }

    /// A precondition with its arguments resolved.
    pub fn resolve(
        &self,
        cond: &CondSpec,
        file: usize,
        from: usize,
        user: &str,
    ) -> Result<Cond, AssetError> {
        let go = |c: &CondSpec| self.resolve(c, file, from, user);
        let with = |name: &str, arg: &Arg, kind: Kind| {
            let at = self.find(file, name, from);
            self.arg(arg, kind, file, at, &format!("{user}: {name}"))
        };
        Ok(match cond {
            CondSpec::Always => Cond::Always,
            CondSpec::Not(inner) => Cond::Not(Box::new(go(inner)?)),
            CondSpec::All(list) => Cond::All(list.iter().map(go).collect::<Result<_, _>>()?),
            CondSpec::Any(list) => Cond::Any(list.iter().map(go).collect::<Result<_, _>>()?),
            CondSpec::GameState(s) => Cond::GameState(*s),
            CondSpec::CanCatchBall => Cond::Atom(Atom::CanCatchBall),
            CondSpec::GrabbersOpen => Cond::Atom(Atom::GrabbersOpen),
            CondSpec::HasBall => Cond::Atom(Atom::HasBall),
            CondSpec::MateHasBall => Cond::Atom(Atom::MateHasBall),
            CondSpec::FastestToBall => Cond::Atom(Atom::FastestToBall),
            CondSpec::BallInOurHalf => Cond::Atom(Atom::BallInOurHalf),
            CondSpec::BallSeen => Cond::Atom(Atom::BallSeen),
            CondSpec::NearKickedBall(a) => Cond::Atom(Atom::NearKickedBall(with(
                "NearKickedBall",
                a,
                Kind::Length,
            )?)),
            CondSpec::FacingDefendPoint(a) => Cond::Atom(Atom::FacingDefendPoint(with(
                "FacingDefendPoint",
                a,
                Kind::Angle,
            )?)),
            CondSpec::FarFromDefendPoint(a) => Cond::Atom(Atom::FarFromDefendPoint(with(
                "FarFromDefendPoint",
                a,
                Kind::Length,
            )?)),
            CondSpec::FacingBall(a) => {
                Cond::Atom(Atom::FacingBall(with("FacingBall", a, Kind::Angle)?))
            }
            CondSpec::BallStatic(a) => {
                Cond::Atom(Atom::BallStatic(with("BallStatic", a, Kind::Speed)?))
            }
            CondSpec::BallNearOurGoal(a) => Cond::Atom(Atom::BallNearOurGoal(with(
                "BallNearOurGoal",
                a,
                Kind::Length,
            )?)),
            CondSpec::BallHeadingToOurGoal(a) => Cond::Atom(Atom::BallHeadingToOurGoal(with(
                "BallHeadingToOurGoal",
                a,
                Kind::Angle,
            )?)),
            CondSpec::BallWithin(a) => {
                Cond::Atom(Atom::BallWithin(with("BallWithin", a, Kind::Length)?))
            }
            CondSpec::OpponentWithin(a) => Cond::Atom(Atom::OpponentWithin(with(
                "OpponentWithin",
                a,
                Kind::Length,
            )?)),
            CondSpec::ShotOpen(a) => Cond::Atom(Atom::ShotOpen(with("ShotOpen", a, Kind::Length)?)),
            CondSpec::BallOnTarget(a) => {
                Cond::Atom(Atom::BallOnTarget(with("BallOnTarget", a, Kind::Length)?))
            }
            CondSpec::BallNearTheirGoal(a) => Cond::Atom(Atom::BallNearTheirGoal(with(
                "BallNearTheirGoal",
                a,
                Kind::Length,
            )?)),
            CondSpec::GoalSideOfBall(a) => Cond::Atom(Atom::GoalSideOfBall(with(
                "GoalSideOfBall",
                a,
                Kind::Length,
            )?)),
        })
    }
}

/// Merge a chain (base first): later files replace entries of the same name.
pub fn merge<'a, K: std::hash::Hash + Eq + Clone + 'a, T>(
    files: &'a [PlanFile],
    pick: impl Fn(&'a PlanFile) -> &'a IndexMap<K, T>,
) -> IndexMap<K, From<'a, T>> {
    let mut out = IndexMap::new();
    for (file, f) in files.iter().enumerate() {
        for (k, value) in pick(f) {
            out.insert(k.clone(), From { value, file });
        }
    }
    out
}
