//! `eomgen import urdf ROBOT.urdf -o robot.json`: robot descriptions to eomgen/1 models.

use std::path::PathBuf;
use std::process::ExitCode;

use eomgen::import::urdf;
use eomgen::model;

/// Arguments of `eomgen import`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    format: Format,
}

#[derive(clap::Subcommand)]
enum Format {
    /// A URDF robot: one coordinate per revolute, continuous or prismatic joint (three per
    /// planar, six per floating joint), a frame and a point per link, a frame of interest
    /// per leaf link, the joint limits, every number a parameter.
    Urdf(UrdfArgs),
}

#[derive(clap::Args)]
struct UrdfArgs {
    /// The URDF file.
    urdf: PathBuf,
    /// Where to write the model (JSON, eomgen/1).
    #[arg(short, long)]
    output: PathBuf,
    /// Keep fixed rotation angles as written: by default an angle within 1e-9 of a
    /// multiple of pi/2 (1.57079632679) becomes exactly that multiple, so that the fixed
    /// rotations simplify.
    #[arg(long)]
    angles_as_written: bool,
    /// The root link floats: six coordinates of its own (three translations in inertial
    /// components and z-y-x angles, singular at pitch = ±pi/2), as a `floating` joint to
    /// the world.
    #[arg(long)]
    floating_base: bool,
    /// An external wrench on LINK (repeatable): six inputs, force at the link's origin
    /// and moment, inertial components; its generalized force is Jᵀ w.
    #[arg(long, value_name = "LINK")]
    wrench: Vec<String>,
}

/// Converts the file; notes go to stderr, the model to `-o`.
pub fn run(args: &Args) -> ExitCode {
    let Format::Urdf(a) = &args.format;
    let options = urdf::Options {
        exact_right_angles: !a.angles_as_written,
        floating_base: a.floating_base,
        wrenches: a.wrench.clone(),
    };
    let imported = match urdf::import_file_with(&a.urdf, &options) {
        Ok(i) => i,
        Err(e) => return super::fail(&e),
    };
    for n in &imported.notes {
        eprintln!("note: {n}");
    }
    if let Err(e) = model::from_str(&imported.json) {
        return super::fail(&format!(
            "the imported model is not valid (a bug in the importer, please report it):\n{e}"
        ));
    }
    match super::output::write(&a.output, &imported.json, &a.urdf) {
        Ok(_) => {
            eprintln!("wrote `{}`", a.output.display());
            ExitCode::SUCCESS
        }
        Err(e) => super::fail(&e),
    }
}
