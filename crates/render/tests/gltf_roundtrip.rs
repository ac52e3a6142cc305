//! The glTF export loads back with the gltf crate, with every instance, camera and light.

use render::gltf_export::to_glb;
use render::reference::ReferenceScene;

#[test]
fn exported_scene_loads_back_with_its_geometry() {
    let r = ReferenceScene::kuka(&crate::common::robots()).expect("loads");
    let scene = r.scene_at(&r.state).expect("valid");
    let bytes = to_glb(&scene, std::slice::from_ref(&r.camera), Some(&r.lighting)).expect("export");
    let parsed = gltf::Gltf::from_slice(&bytes).expect("valid glb");
    assert_eq!(parsed.meshes().count(), scene.instances.len());
    assert_eq!(parsed.cameras().count(), 1);
    assert_eq!(parsed.lights().map(|l| l.count()), Some(1));
    let (doc, buffers, _) = gltf::import_slice(&bytes).expect("buffers load");
    let blob = |b: gltf::Buffer| buffers.get(b.index()).map(|d| &d.0[..]);
    for (node, inst) in doc
        .nodes()
        .filter(|n| n.mesh().is_some())
        .zip(&scene.instances)
    {
        let mesh = node.mesh().expect("mesh node");
        let primitive = mesh.primitives().next().expect("one primitive");
        let reader = primitive.reader(blob);
        let positions: Vec<[f32; 3]> = reader.read_positions().expect("positions").collect();
        assert_eq!(positions, inst.mesh.positions);
        let indices: Vec<u32> = reader.read_indices().expect("indices").into_u32().collect();
        assert_eq!(indices.len(), inst.mesh.triangles.len() * 3);
        let m = node.transform().matrix();
        let h = inst.world_from_mesh.to_homogeneous();
        for c in 0..4 {
            for r in 0..4 {
                assert!((f64::from(m[c][r]) - h[(r, c)]).abs() < 1e-6);
            }
        }
        let albedo = primitive
            .material()
            .pbr_metallic_roughness()
            .base_color_factor();
        assert_eq!(&albedo[..3], &inst.surface.albedo[..]);
    }
}
