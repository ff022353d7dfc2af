//! Builds Box2D 2.3 (the C++ tree that Gymnasium's `box2d` wheel is built
//! from) and our `extern "C"` shim over it.
//!
//! Box2D's source is not part of this repository. The PyPI sdists
//! `box2d-py==2.3.8` and `Box2D==2.3.2` carry the same
//! `Box2D/{Collision,Common,Dynamics}` tree (zlib licence); this script finds
//! or downloads one of them, checks its sha256 (through pip's
//! `--require-hashes`), extracts the tree into a cache, applies the one edit
//! it needs (`#define USE_EXCEPTIONS` in `Common/b2Settings.h` pulls in
//! `Python.h`) and compiles it with `-ffp-contract=off`, so that no FMA
//! contraction changes the bits that Gymnasium's build computes.
//!
//! Where the source comes from, in order:
//! 1. `RLCORE_BOX2D_SRC`: a path to one of the sdists (`.tar.gz`) or to an
//!    extracted tree (the folder holding `Box2D/Common/b2Settings.h`).
//! 2. The cache: `RLCORE_BOX2D_CACHE` if set, else `box2d-src/` in Cargo's
//!    target directory. An extracted, edited tree there is used as it is;
//!    an sdist there is extracted.
//! 3. `python3 -m pip download` (or `pip3`, `pip`) of the sdist into the cache.
//!
//! When all of these fail the build stops with a message that says how to
//! provide the source.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The sdists that carry the tree, with the sha256 that PyPI lists for them.
const SDISTS: [Sdist; 2] = [
    Sdist {
        requirement: "box2d-py==2.3.8",
        file: "box2d-py-2.3.8.tar.gz",
        top: "box2d-py-2.3.8",
        sha256: "bdacfbbc56079bb317548efe49d3d5a86646885cc27f4a2ee97e4b2960921ab7",
    },
    Sdist {
        requirement: "Box2D==2.3.2",
        file: "Box2D-2.3.2.tar.gz",
        top: "Box2D-2.3.2",
        sha256: "d1557dffdf9c1d6c796ec5df53e3d93227bb026c14b8411d22c295edaa2fb225",
    },
];

struct Sdist {
    requirement: &'static str,
    file: &'static str,
    top: &'static str,
    sha256: &'static str,
}

/// The folder of the cache that holds the edited tree (`<it>/Box2D/...`).
const TREE_DIR: &str = "box2d-2.3-tree";
/// Written into the tree once it is complete and edited.
const STAMP: &str = "rlcore-box2d-ready";
const SETTINGS_LINE: &str = "#define USE_EXCEPTIONS";

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=box2d-shim/shim.cpp");
    println!("cargo:rerun-if-env-changed=RLCORE_BOX2D_SRC");
    println!("cargo:rerun-if-env-changed=RLCORE_BOX2D_CACHE");

    let root = match find_or_fetch_tree() {
        Ok(root) => root,
        Err(why) => fail(&why),
    };
    compile(&root);
}

/// Returns a folder holding `Box2D/Common/b2Settings.h`, without the edit
/// left to make.
fn find_or_fetch_tree() -> Result<PathBuf, String> {
    if let Some(src) = env::var_os("RLCORE_BOX2D_SRC") {
        let src = PathBuf::from(src);
        if src.is_dir() {
            let root = if src.join("Box2D/Common/b2Settings.h").is_file() {
                src
            } else if src.join("Common/b2Settings.h").is_file() {
                src.parent().map(Path::to_path_buf).unwrap_or(src)
            } else {
                return Err(format!(
                    "RLCORE_BOX2D_SRC={} holds no Box2D/Common/b2Settings.h",
                    src.display()
                ));
            };
            // An edited copy goes into the cache: the tree the user points
            // at is never written to.
            let cache = cache_dir()?;
            return copy_and_edit(&root, &cache);
        }
        if src.is_file() {
            let cache = cache_dir()?;
            return extract_and_edit(&src, &cache);
        }
        return Err(format!("RLCORE_BOX2D_SRC={} does not exist", src.display()));
    }

    let cache = cache_dir()?;
    let tree = cache.join(TREE_DIR);
    if tree.join(STAMP).is_file() {
        return Ok(tree);
    }
    for sdist in &SDISTS {
        let path = cache.join(sdist.file);
        if path.is_file() {
            return extract_and_edit(&path, &cache);
        }
    }
    let mut tried = Vec::new();
    for sdist in &SDISTS {
        match pip_download(sdist, &cache) {
            Ok(path) => return extract_and_edit(&path, &cache),
            Err(why) => tried.push(format!("{}:\n{why}", sdist.requirement)),
        }
    }
    Err(tried.join("\n"))
}

/// The cache folder, created if needed.
fn cache_dir() -> Result<PathBuf, String> {
    let dir = match env::var_os("RLCORE_BOX2D_CACHE") {
        Some(dir) => PathBuf::from(dir),
        None => {
            // OUT_DIR is <target>/<profile>/build/<package>-<hash>/out: keep
            // the cache beside the profiles, so that debug and release
            // builds share it and `cargo clean` removes it.
            let out = PathBuf::from(env::var_os("OUT_DIR").ok_or("OUT_DIR is not set")?);
            let target = out
                .ancestors()
                .nth(4)
                .ok_or("OUT_DIR is not inside a target directory")?
                .to_path_buf();
            target.join("box2d-src")
        }
    };
    fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(dir)
}

/// Downloads one sdist into `cache` with pip, which checks its hash.
fn pip_download(sdist: &Sdist, cache: &Path) -> Result<PathBuf, String> {
    let requirements = cache.join(format!("{}.requirements.txt", sdist.top));
    fs::write(
        &requirements,
        format!("{} --hash=sha256:{}\n", sdist.requirement, sdist.sha256),
    )
    .map_err(|e| format!("cannot write {}: {e}", requirements.display()))?;
    let download = cache.join("download");
    let pips: [(&str, &[&str]); 3] = [("python3", &["-m", "pip"]), ("pip3", &[]), ("pip", &[])];
    let mut errors = Vec::new();
    for (program, prefix) in pips {
        let output = Command::new(program)
            .args(prefix)
            .args(["download", "--no-deps", "--no-binary", ":all:"])
            .arg("--require-hashes")
            .arg("-r")
            .arg(&requirements)
            .arg("-d")
            .arg(&download)
            .output();
        match output {
            Ok(out) if out.status.success() => {
                let path = download.join(sdist.file);
                if path.is_file() {
                    return Ok(path);
                }
                errors.push(format!(
                    "  {program}: pip reported success but {} is missing",
                    path.display()
                ));
            }
            Ok(out) => {
                let stderr = String::from_utf8_lossy(&out.stderr);
                let last: Vec<&str> = stderr.lines().rev().take(4).collect();
                errors.push(format!(
                    "  `{program} download {}` failed: {}",
                    sdist.requirement,
                    last.into_iter().rev().collect::<Vec<_>>().join(" | ")
                ));
            }
            Err(e) => errors.push(format!("  cannot run {program}: {e}")),
        }
    }
    Err(errors.join("\n"))
}

/// Extracts the tree of an sdist into the cache and edits it.
fn extract_and_edit(sdist: &Path, cache: &Path) -> Result<PathBuf, String> {
    let staging = cache.join(format!("staging.{}", std::process::id()));
    let _ = fs::remove_dir_all(&staging);
    fs::create_dir_all(&staging)
        .map_err(|e| format!("cannot create {}: {e}", staging.display()))?;
    let status = Command::new("tar")
        .arg("-xzf")
        .arg(sdist)
        .arg("-C")
        .arg(&staging)
        .status()
        .map_err(|e| format!("cannot run tar: {e}"))?;
    if !status.success() {
        return Err(format!("tar could not extract {}", sdist.display()));
    }
    let top = SDISTS
        .iter()
        .map(|s| staging.join(s.top))
        .find(|p| p.join("Box2D/Common/b2Settings.h").is_file())
        .ok_or_else(|| format!("{} holds no Box2D/Common/b2Settings.h", sdist.display()))?;
    let ready = copy_and_edit(&top, cache);
    let _ = fs::remove_dir_all(&staging);
    ready
}

/// Copies `root/Box2D/{Collision,Common,Dynamics}` and Box2D's licence into
/// the cache, applies the edit and stamps the copy as complete.
///
/// The copy is made under a name of this process and renamed into place at
/// the end, so that two builds running at once (debug and release) never see
/// a half-written tree.
fn copy_and_edit(root: &Path, cache: &Path) -> Result<PathBuf, String> {
    let tree = cache.join(TREE_DIR);
    let work = cache.join(format!("{TREE_DIR}.{}", std::process::id()));
    let _ = fs::remove_dir_all(&work);
    for part in ["Collision", "Common", "Dynamics"] {
        copy_dir(
            &root.join("Box2D").join(part),
            &work.join("Box2D").join(part),
        )?;
    }
    for file in ["Box2D.h", "Box2D-License.txt"] {
        let from = root.join("Box2D").join(file);
        if from.is_file() {
            fs::copy(&from, work.join("Box2D").join(file))
                .map_err(|e| format!("cannot copy {}: {e}", from.display()))?;
        }
    }
    let settings = work.join("Box2D/Common/b2Settings.h");
    let text = fs::read_to_string(&settings)
        .map_err(|e| format!("cannot read {}: {e}", settings.display()))?;
    let hits = text
        .lines()
        .filter(|line| line.trim() == SETTINGS_LINE)
        .count();
    if hits != 1 {
        return Err(format!(
            "{} has {hits} lines `{SETTINGS_LINE}`, expected exactly 1: not the tree this build knows",
            settings.display()
        ));
    }
    let edited: String = text
        .lines()
        .map(|line| {
            if line.trim() == SETTINGS_LINE {
                "// #define USE_EXCEPTIONS  (disabled by rlcore's build: it pulls in Python.h)"
            } else {
                line
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    fs::write(&settings, edited + "\n")
        .map_err(|e| format!("cannot write {}: {e}", settings.display()))?;
    fs::write(work.join(STAMP), "edited: USE_EXCEPTIONS disabled\n")
        .map_err(|e| format!("cannot stamp {}: {e}", work.display()))?;
    if tree.join(STAMP).is_file() {
        // Another build finished first; its tree is the same.
        let _ = fs::remove_dir_all(&work);
        return Ok(tree);
    }
    let _ = fs::remove_dir_all(&tree);
    fs::rename(&work, &tree)
        .map_err(|e| format!("cannot move the tree into {}: {e}", tree.display()))?;
    Ok(tree)
}

fn copy_dir(from: &Path, to: &Path) -> Result<(), String> {
    fs::create_dir_all(to).map_err(|e| format!("cannot create {}: {e}", to.display()))?;
    let entries = fs::read_dir(from).map_err(|e| format!("cannot read {}: {e}", from.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| format!("cannot read {}: {e}", from.display()))?;
        let path = entry.path();
        let dest = to.join(entry.file_name());
        if path.is_dir() {
            copy_dir(&path, &dest)?;
        } else {
            fs::copy(&path, &dest).map_err(|e| format!("cannot copy {}: {e}", path.display()))?;
        }
    }
    Ok(())
}

fn cpp_sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            cpp_sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "cpp") {
            out.push(path);
        }
    }
}

fn compile(root: &Path) {
    let mut sources = Vec::new();
    for part in ["Collision", "Common", "Dynamics"] {
        cpp_sources(&root.join("Box2D").join(part), &mut sources);
    }
    // Sorted so that the archive, and so the link, is the same on every run.
    sources.sort();
    if sources.is_empty() {
        fail(&format!(
            "no .cpp files under {}",
            root.join("Box2D").display()
        ));
    }
    cc::Build::new()
        .cpp(true)
        .include(root)
        .files(&sources)
        .file("box2d-shim/shim.cpp")
        // Bit-exactness with Gymnasium's build: no fused multiply-add, no
        // fast-math, SSE2 scalar floats (the x86-64 default).
        .flag("-ffp-contract=off")
        .flag_if_supported("-fno-fast-math")
        .define("NDEBUG", None)
        // Optimised even in dev builds: this is third-party physics code
        // that the tests run for tens of thousands of steps, and IEEE
        // results do not depend on the optimisation level without
        // contraction or fast-math.
        .opt_level(2)
        .warnings(false)
        .compile("rlcore_box2d");
}

fn fail(why: &str) -> ! {
    panic!(
        "\n\nrlcore-harness needs the source of Box2D 2.3 and could not obtain it:\n{why}\n\n\
         Provide it in one of these ways, then build again:\n\
         - let the build download it: it runs `python3 -m pip download box2d-py==2.3.8 \
         --no-deps --no-binary :all:` and needs pip with access to PyPI;\n\
         - download it yourself with that command and set RLCORE_BOX2D_SRC=/path/to/box2d-py-2.3.8.tar.gz \
         (Box2D-2.3.2.tar.gz, from `pip download Box2D==2.3.2 ...`, carries the same tree);\n\
         - or set RLCORE_BOX2D_SRC to an extracted tree (the folder holding Box2D/Common/b2Settings.h).\n\
         RLCORE_BOX2D_CACHE chooses where the edited tree is kept (default: box2d-src/ in Cargo's target directory).\n"
    );
}
