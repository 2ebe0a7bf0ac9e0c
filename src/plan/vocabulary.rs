//! The action vocabulary: each action's name, its typed arguments and the Rust type that runs it.
//!
//! The compiler checks every `action:` of a plan against a [`Vocabulary`];
//! the planner's Act stage runs one system per entry. The built-in entries
//! are the actions folder's; a program (or a test) can add its own with
//! `AddAction::add_action`.

use std::any::TypeId;

use bevy_ecs::prelude::Resource;

/// What an argument or param measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// mm.
    Length,
    /// Degrees in the file, radians at run time.
    Angle,
    /// Seconds.
    Time,
    /// mm/s.
    Speed,
    /// A plain number.
    Count,
}

impl Kind {
    /// How the kind is written in a plan, for messages.
    pub fn unit(self) -> &'static str {
        match self {
            Kind::Length => "a length (Mm)",
            Kind::Angle => "an angle (Deg)",
            Kind::Time => "a time (S)",
            Kind::Speed => "a speed (MmPerS)",
            Kind::Count => "a number (Count)",
        }
    }
}

/// The most arguments an action takes.
pub const MAX_ARGS: usize = 16;

/// One argument of an action.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArgDef {
    /// Its name in the plan; a left-out argument takes the param of this name.
    pub name: &'static str,
    /// What it measures.
    pub kind: Kind,
    /// What it does, for `docs/plans.md` and messages.
    pub doc: &'static str,
}

impl ArgDef {
    /// An argument.
    pub const fn new(name: &'static str, kind: Kind, doc: &'static str) -> ArgDef {
        ArgDef { name, kind, doc }
    }
}

/// One action of the vocabulary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ActionDef {
    /// Its name in plans, e.g. `GoToStaticBall`.
    pub name: &'static str,
    /// What it does.
    pub doc: &'static str,
    /// Its arguments, in the order its system reads them.
    pub args: &'static [ArgDef],
}

/// An action's entry with the type whose system runs it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry {
    /// The definition.
    pub def: ActionDef,
    /// The Rust type of the action (its system matches on it).
    pub kind: TypeId,
}

/// The actions a plan may use.
#[derive(Debug, Clone, Default, PartialEq, Eq, Resource)]
pub struct Vocabulary {
    entries: Vec<Entry>,
}

impl Vocabulary {
    /// Add an action; a second entry of the same name replaces the first.
    ///
    /// # Panics
    /// If the definition has more than [`MAX_ARGS`] arguments (a programming
    /// error in the action's file, found by its first test).
    pub fn add(&mut self, def: ActionDef, kind: TypeId) {
        assert!(
            def.args.len() <= MAX_ARGS,
            "action {} has more than {MAX_ARGS} arguments",
            def.name
        );
        self.entries.retain(|e| e.def.name != def.name);
        self.entries.push(Entry { def, kind });
    }

    /// The entry of an action by name.
    pub fn find(&self, name: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.def.name == name)
    }

    /// Every entry, in the order added.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// Every action's name.
    pub fn names(&self) -> Vec<&'static str> {
        self.entries.iter().map(|e| e.def.name).collect()
    }
}
