//! `crab`: the command line arrives in the next commit.

fn main() {
    println!("crab {}", env!("CARGO_PKG_VERSION"));
}
