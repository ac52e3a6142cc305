//! How model files are read: where `package://NAME/...` mesh references point, whether
//! absolute mesh paths are allowed, and what to do with a mesh that cannot be used.
//!
//! Resolution follows the ROS tools. `package://NAME/REST` is looked up, first match wins, in
//! 1. the package paths given by the caller (`--package-path`), in order: `NAME=DIR` names the
//!    root of package NAME; a plain `DIR` is package NAME itself (its folder is named NAME or
//!    its `package.xml` says `<name>NAME</name>`) or holds it (`DIR/NAME`, or a `package.xml`
//!    naming NAME at most three folders down, as `ROS_PACKAGE_PATH` entries are searched);
//! 2. `ROS_PACKAGE_PATH` entries (the same way) and `AMENT_PREFIX_PATH` prefixes
//!    (`PREFIX/share/NAME`), when [`LoadOptions::with_ros_environment`] was called;
//! 3. the model file's ancestor folders, nearest first: one named NAME or holding a
//!    `package.xml` naming NAME, or (pybullet_data's layout) one holding a folder NAME.
//!
//! Containment: `REST` may not leave the package root it resolved to (no `..` above it, no
//! symbolic link out of it), and a relative reference may not leave the model file's folder.
//! Absolute paths (`/x.stl`, `file:///x.stl`) are refused unless
//! [`LoadOptions::allow_absolute_mesh_paths`] is set. This room reads files only; it never
//! touches the network.

use crate::mesh::MeshError;
use std::path::{Component, Path, PathBuf};

/// Where `package://` references may be found (see the module docs for the search order).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PackagePath {
    /// `NAME=DIR`: the root of package NAME is DIR.
    Named {
        /// The package name.
        name: String,
        /// Its root folder.
        root: PathBuf,
    },
    /// A folder that is a package or holds packages (a `ROS_PACKAGE_PATH` entry).
    Search(PathBuf),
    /// An ament install prefix: package NAME is `PREFIX/share/NAME`.
    AmentPrefix(PathBuf),
}

impl std::str::FromStr for PackagePath {
    type Err = std::convert::Infallible;

    /// `NAME=DIR` (NAME without `/`) names one package; anything else is a search folder.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.split_once('=') {
            Some((name, dir)) if !name.is_empty() && !name.contains(['/', '\\']) => {
                PackagePath::Named {
                    name: name.to_string(),
                    root: PathBuf::from(dir),
                }
            }
            _ => PackagePath::Search(PathBuf::from(s)),
        })
    }
}

/// What to do with mesh shapes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MeshPolicy {
    /// Load every mesh; one that cannot be resolved or read is an error.
    #[default]
    Required,
    /// Load the meshes that can be used; drop the others with a warning naming them.
    SkipUnusable,
    /// Read no mesh file at all (a kinematics-only load): mesh shapes are dropped.
    Skip,
}

/// How to read a model file. The default resolves relative mesh paths only, refuses absolute
/// ones, needs every mesh, and reads no environment variable.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Where `package://` references are looked up, in order.
    pub package_paths: Vec<PackagePath>,
    /// Whether `/abs/mesh.stl` and `file:///abs/mesh.stl` are allowed.
    pub allow_absolute_mesh_paths: bool,
    /// What to do with mesh shapes.
    pub meshes: MeshPolicy,
    /// How large a model file may be.
    pub limits: ReaderLimits,
}

/// Resource limits of a model load (defaults in [`crate::limits`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReaderLimits {
    /// Largest model file read, bytes.
    pub max_model_bytes: u64,
    /// Most links a model may have.
    pub max_links: usize,
}

impl Default for ReaderLimits {
    fn default() -> Self {
        Self {
            max_model_bytes: crate::limits::MAX_MODEL_BYTES,
            max_links: crate::limits::MAX_LINKS,
        }
    }
}

impl LoadOptions {
    /// Appends the `ROS_PACKAGE_PATH` entries and the `AMENT_PREFIX_PATH` prefixes of the
    /// environment (after the paths already given).
    pub fn with_ros_environment(mut self) -> Self {
        let split = |var: &str| -> Vec<PathBuf> {
            std::env::var_os(var)
                .map(|v| {
                    std::env::split_paths(&v)
                        .filter(|p| !p.as_os_str().is_empty())
                        .collect()
                })
                .unwrap_or_default()
        };
        self.package_paths.extend(
            split("ROS_PACKAGE_PATH")
                .into_iter()
                .map(PackagePath::Search),
        );
        self.package_paths.extend(
            split("AMENT_PREFIX_PATH")
                .into_iter()
                .map(PackagePath::AmentPrefix),
        );
        self
    }
}

/// Resolves the mesh references of one model file.
#[derive(Clone, Copy, Debug)]
pub struct MeshResolver<'a> {
    /// The model file (its folder bounds relative references; its ancestors may be packages).
    pub model_file: &'a Path,
    /// The options.
    pub options: &'a LoadOptions,
}

impl MeshResolver<'_> {
    fn model_dir(&self) -> PathBuf {
        self.model_file
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default()
    }

    /// The file `reference` (as written in the model) names.
    pub fn resolve(&self, reference: &str) -> Result<PathBuf, MeshError> {
        if let Some(rest) = reference.strip_prefix("package://") {
            let (name, inner) = rest.split_once('/').ok_or_else(|| {
                MeshError::Path(format!(
                    "\"{reference}\" names no file inside the package; write package://NAME/path/to/mesh"
                ))
            })?;
            let root = self.package_root(name).ok_or_else(|| {
                MeshError::Path(format!(
                    "package \"{name}\" was not found ({}); pass --package-path {name}=DIR (DIR: the package's folder) or --package-path DIR (a folder holding it), or set ROS_PACKAGE_PATH",
                    self.searched()
                ))
            })?;
            return contained(&root, inner, reference, &format!("package \"{name}\""));
        }
        let stripped = reference.strip_prefix("file://").unwrap_or(reference);
        if stripped.contains("://") {
            return Err(MeshError::Path(format!(
                "the scheme of \"{reference}\" is not supported; use package://NAME/..., a path relative to the model's folder, or an absolute path with --allow-absolute-mesh-paths"
            )));
        }
        let path = Path::new(stripped);
        if path.has_root() {
            if !self.options.allow_absolute_mesh_paths {
                return Err(MeshError::Path(format!(
                    "\"{reference}\" is an absolute path, refused by default; pass --allow-absolute-mesh-paths to allow it, or give a path relative to the model's folder"
                )));
            }
            return Ok(path.to_path_buf());
        }
        contained(&self.model_dir(), stripped, reference, "the model's folder")
    }

    /// Where package roots were looked for, for the message when none matched.
    fn searched(&self) -> String {
        let mut places: Vec<String> = self
            .options
            .package_paths
            .iter()
            .map(|p| match p {
                PackagePath::Named { name, root } => format!("{name}={}", root.display()),
                PackagePath::Search(d) => d.display().to_string(),
                PackagePath::AmentPrefix(d) => format!("{}/share", d.display()),
            })
            .collect();
        places.push(format!("the ancestors of {}", self.model_dir().display()));
        format!("searched {}", places.join(", "))
    }

    /// The root folder of package `name`, if any place holds it.
    pub fn package_root(&self, name: &str) -> Option<PathBuf> {
        for p in &self.options.package_paths {
            let found = match p {
                PackagePath::Named { name: n, root } => (n == name).then(|| root.clone()),
                PackagePath::Search(dir) => {
                    if is_package(dir, name) {
                        Some(dir.clone())
                    } else if dir.join(name).is_dir() {
                        Some(dir.join(name))
                    } else {
                        find_package_below(dir, name, 3)
                    }
                }
                PackagePath::AmentPrefix(prefix) => {
                    let d = prefix.join("share").join(name);
                    d.is_dir().then_some(d)
                }
            };
            if found.is_some() {
                return found;
            }
        }
        let dir = std::path::absolute(self.model_dir()).unwrap_or_else(|_| self.model_dir());
        for ancestor in dir.ancestors() {
            if is_package(ancestor, name) {
                return Some(ancestor.to_path_buf());
            }
            if ancestor.join(name).is_dir() {
                return Some(ancestor.join(name));
            }
        }
        None
    }
}

/// Whether `dir` is package `name`: named so, or with a package.xml naming it.
fn is_package(dir: &Path, name: &str) -> bool {
    dir.is_dir()
        && (dir.file_name().is_some_and(|n| n == name)
            || package_xml_name(dir).as_deref() == Some(name))
}

/// The `<name>` of `dir/package.xml`, if it has one.
fn package_xml_name(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    let doc = roxmltree::Document::parse(&text).ok()?;
    doc.root_element()
        .children()
        .find(|n| n.has_tag_name("name"))
        .and_then(|n| n.text())
        .map(|t| t.trim().to_string())
}

/// A folder at most `depth` levels below `dir` whose package.xml names `name`.
fn find_package_below(dir: &Path, name: &str, depth: usize) -> Option<PathBuf> {
    if depth == 0 {
        return None;
    }
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    entries.sort();
    entries
        .iter()
        .find(|p| package_xml_name(p).as_deref() == Some(name))
        .cloned()
        .or_else(|| {
            entries
                .iter()
                .find_map(|p| find_package_below(p, name, depth - 1))
        })
}

/// `root/inner`, refusing an `inner` that is absolute or leaves `root` (by `..` or, when the
/// file exists, by a symbolic link).
fn contained(root: &Path, inner: &str, reference: &str, what: &str) -> Result<PathBuf, MeshError> {
    let rel = Path::new(inner);
    let mut depth: i64 = 0;
    for c in rel.components() {
        match c {
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            Component::ParentDir => depth -= 1,
            Component::RootDir | Component::Prefix(_) => {
                return Err(MeshError::Path(format!(
                    "\"{reference}\" is an absolute path; give a path relative to {what}"
                )));
            }
        }
        if depth < 0 {
            return Err(MeshError::Path(format!(
                "\"{reference}\" leaves {what}; meshes must lie in or below {}",
                root.display()
            )));
        }
    }
    let file = root.join(rel);
    if let (Ok(real_root), Ok(real_file)) = (root.canonicalize(), file.canonicalize())
        && !real_file.starts_with(&real_root)
    {
        return Err(MeshError::Path(format!(
            "\"{reference}\" leaves {what} through a symbolic link (it is {}); meshes must lie in or below {}",
            real_file.display(),
            real_root.display()
        )));
    }
    Ok(file)
}

/// Resolves `reference` against `base_dir` the way relative URDF references are: no absolute
/// path, no scheme but `file://` with a relative path, no `..` above `base_dir`.
pub fn resolve_relative(base_dir: &Path, reference: &str) -> Result<PathBuf, MeshError> {
    let stripped = reference.strip_prefix("file://").unwrap_or(reference);
    if stripped.contains("://") {
        return Err(MeshError::Path(format!(
            "the scheme of \"{reference}\" is not supported; give a path relative to the model's folder"
        )));
    }
    if Path::new(stripped).has_root() {
        return Err(MeshError::Path(format!(
            "\"{reference}\" is an absolute path; give a path relative to the model's folder"
        )));
    }
    contained(base_dir, stripped, reference, "the model's folder")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("artrack-options-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("temp dir");
        d
    }

    #[test]
    fn package_paths_parse_named_and_search_forms() {
        assert_eq!(
            "robot_description=/opt/r".parse::<PackagePath>(),
            Ok(PackagePath::Named {
                name: "robot_description".into(),
                root: "/opt/r".into()
            })
        );
        assert_eq!(
            "/opt/ws/src".parse::<PackagePath>(),
            Ok(PackagePath::Search("/opt/ws/src".into()))
        );
        assert_eq!(
            "/a=b/c".parse::<PackagePath>(),
            Ok(PackagePath::Search("/a=b/c".into()))
        );
    }

    #[test]
    fn package_references_resolve_by_option_ancestor_and_package_xml() {
        let d = temp("resolve");
        let pkg = d.join("src/my_robot");
        std::fs::create_dir_all(pkg.join("urdf")).expect("dirs");
        std::fs::create_dir_all(pkg.join("meshes")).expect("dirs");
        std::fs::write(
            pkg.join("package.xml"),
            "<package format=\"3\"><name>robot_description</name></package>",
        )
        .expect("write");
        let urdf = pkg.join("urdf/r.urdf");
        let none = LoadOptions::default();
        let r = MeshResolver {
            model_file: &urdf,
            options: &none,
        };
        // An ancestor with a package.xml naming the package, and one named like it.
        assert!(
            r.resolve("package://robot_description/meshes/a.stl")
                .expect("ancestor package.xml")
                .ends_with("my_robot/meshes/a.stl")
        );
        assert!(r.resolve("package://my_robot/meshes/a.stl").is_ok());
        // The ancestor holding a folder of that name (pybullet_data's layout).
        assert!(
            r.resolve("package://meshes/a.stl")
                .expect("ancestor holding meshes/")
                .ends_with("my_robot/meshes/a.stl")
        );
        let e = r
            .resolve("package://other/a.stl")
            .expect_err("unknown package");
        assert!(e.to_string().contains("--package-path other=DIR"), "{e}");
        // Containment within the package root.
        let e = r
            .resolve("package://robot_description/../../x.stl")
            .expect_err("leaves the package");
        assert!(e.to_string().contains("leaves package"), "{e}");
        // A search folder finds package.xml below it; a named path wins over ancestors.
        let elsewhere = temp("resolve-elsewhere");
        let search = LoadOptions {
            package_paths: vec![
                PackagePath::Search(d.clone()),
                PackagePath::Named {
                    name: "meshes".into(),
                    root: elsewhere.clone(),
                },
            ],
            ..LoadOptions::default()
        };
        let model = elsewhere.join("r.urdf");
        let r = MeshResolver {
            model_file: &model,
            options: &search,
        };
        assert!(
            r.resolve("package://robot_description/meshes/a.stl")
                .expect("found below the search folder")
                .ends_with("src/my_robot/meshes/a.stl")
        );
        assert_eq!(
            r.resolve("package://meshes/a.stl").expect("named"),
            elsewhere.join("a.stl")
        );
        let _ = std::fs::remove_dir_all(&d);
        let _ = std::fs::remove_dir_all(&elsewhere);
    }

    #[test]
    fn ament_prefixes_hold_share_name() {
        let d = temp("ament");
        std::fs::create_dir_all(d.join("share/arm_description/meshes")).expect("dirs");
        let opts = LoadOptions {
            package_paths: vec![PackagePath::AmentPrefix(d.clone())],
            ..LoadOptions::default()
        };
        let model = Path::new("/nowhere/r.urdf");
        let r = MeshResolver {
            model_file: model,
            options: &opts,
        };
        assert_eq!(
            r.resolve("package://arm_description/meshes/a.dae")
                .expect("ament"),
            d.join("share/arm_description/meshes/a.dae")
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn absolute_paths_need_the_flag_and_relative_ones_stay_inside() {
        let model = Path::new("/models/robot/r.urdf");
        let strict = LoadOptions::default();
        let r = MeshResolver {
            model_file: model,
            options: &strict,
        };
        assert_eq!(
            r.resolve("meshes/a.stl"),
            Ok(PathBuf::from("/models/robot/meshes/a.stl"))
        );
        assert!(r.resolve("meshes/../a.stl").is_ok());
        assert!(r.resolve("../other/a.stl").is_err());
        for abs in ["/etc/a.stl", "file:///etc/a.stl"] {
            let e = r.resolve(abs).expect_err("absolute refused");
            assert!(e.to_string().contains("--allow-absolute-mesh-paths"), "{e}");
        }
        assert!(r.resolve("http://example.invalid/a.stl").is_err());
        let lax = LoadOptions {
            allow_absolute_mesh_paths: true,
            ..LoadOptions::default()
        };
        let r = MeshResolver {
            model_file: model,
            options: &lax,
        };
        assert_eq!(
            r.resolve("file:///data/a.stl"),
            Ok(PathBuf::from("/data/a.stl"))
        );
    }
}
