// The 3-D view: the robot's primitives (a capsule is a cylinder and two spheres) posed from the
// run, coloured by their segment's zone, the closest pair's witness line, the gaze capsules while
// on, the targets and each hand's goal. World frame W: z up, x forward.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export const kZoneColors = [0x33bf4d, 0xffcc0d, 0xe62619];  // green, yellow, red (the markers' colours)
const kVirtualColor = 0x9955e6;  // gaze capsules, held objects: translucent purple
const kHidden = 3;               // zone value of a disabled segment

export const kDefaultView = { position: [2.3, -1.7, 1.5], target: [0.15, 0.0, 0.75], fov: 40 };

export class RunScene {
  constructor(container, meta, arrays) {
    this.meta = meta;
    this.arrays = arrays;
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(1);  // screenshots and pixel checks map 1:1 to CSS pixels
    this.renderer.setClearColor(0x1d2127);
    container.appendChild(this.renderer.domElement);
    this.canvas = this.renderer.domElement;

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(kDefaultView.fov, 1, 0.02, 100);
    this.camera.up.set(0, 0, 1);
    this.scene.add(this.camera);
    this.scene.add(new THREE.AmbientLight(0xffffff, 1.2));
    const headlight = new THREE.DirectionalLight(0xffffff, 1.8);
    headlight.position.set(0.5, 0.8, 1);  // follows the camera: the faces one looks at are lit
    this.camera.add(headlight);
    const grid = new THREE.GridHelper(4, 40, 0x59606b, 0x3a4048);
    grid.rotation.x = Math.PI / 2;  // GridHelper lies in x-z; the floor of W is x-y
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(0.25));

    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.addEventListener('change', () => this.onChange && this.onChange());

    this.zoneMaterials = kZoneColors.map((c) => new THREE.MeshLambertMaterial({ color: c }));
    this.virtualMaterial = new THREE.MeshLambertMaterial({
      color: kVirtualColor, transparent: true, opacity: 0.3, depthWrite: false,
    });
    const sphere = new THREE.SphereGeometry(1, 28, 18);
    const cylinder = new THREE.CylinderGeometry(1, 1, 1, 28, 1, true);  // along y, centred
    this.primitives = meta.primitives.map((p) => {
      const group = new THREE.Group();
      const robot = meta.segments[p.segment].robot;
      const material = robot ? this.zoneMaterials[0] : this.virtualMaterial;
      const parts = [new THREE.Mesh(sphere, material)];
      if (p.capsule) parts.push(new THREE.Mesh(sphere, material), new THREE.Mesh(cylinder, material));
      for (const part of parts) {
        part.renderOrder = robot ? 0 : 1;  // translucent capsules after the opaque robot
        group.add(part);
      }
      this.scene.add(group);
      return { spec: p, group, parts, robot };
    });

    const witness = new THREE.MeshBasicMaterial({ color: 0xffffff });
    this.closestLine = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
      new THREE.LineBasicMaterial({ color: 0xffffff }));
    this.witnessA = new THREE.Mesh(sphere, witness);
    this.witnessB = new THREE.Mesh(sphere, witness);
    for (const w of [this.witnessA, this.witnessB]) w.scale.setScalar(0.006);
    this.scene.add(this.closestLine, this.witnessA, this.witnessB);

    const cube = new THREE.BoxGeometry(1, 1, 1);
    const marker = (geometry, color, size) => {
      const m = new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({ color }));
      m.scale.setScalar(size);
      this.scene.add(m);
      return m;
    };
    this.goals = [0, 1].map(() => marker(cube, 0x2673ff, 0.03));
    this.tracked = [0, 1].map(() => marker(sphere, 0xff8c0d, 0.02));
    this.truth = [0, 1].map(() => marker(sphere, 0xf2f2f2, 0.0125));

    this.setView(kDefaultView);
    this._tmpA = new THREE.Vector3();
    this._tmpB = new THREE.Vector3();
    this._axis = new THREE.Vector3();
    this._up = new THREE.Vector3(0, 1, 0);
  }

  setView({ position, target, fov }) {
    this.camera.position.set(...position);
    this.controls.target.set(...target);
    this.camera.fov = fov;
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  resize(width, height) {
    this.renderer.setSize(width, height, true);
    this.camera.aspect = width / Math.max(1, height);
    this.camera.updateProjectionMatrix();
  }

  setTick(i) {
    const { meta, arrays } = this;
    const stride = meta.prim_stride;
    const base = i * stride;
    const zones = arrays.zones;
    const S = meta.segments.length;
    const P = arrays.prims;
    const q = meta.prim_scale;  // metres per stored unit (int16 of 0.1 mm, or float32 of 1 m)
    for (const prim of this.primitives) {
      const { spec, group, parts, robot } = prim;
      const zone = zones[i * S + spec.segment];
      group.visible = zone !== kHidden;
      if (!group.visible) continue;
      const material = robot ? this.zoneMaterials[zone] : this.virtualMaterial;
      const o = base + spec.offset;
      const a = this._tmpA.set(P[o] * q, P[o + 1] * q, P[o + 2] * q);
      parts[0].position.copy(a);
      parts[0].scale.setScalar(spec.radius);
      parts[0].material = material;
      if (!spec.capsule) continue;
      const b = this._tmpB.set(P[o + 3] * q, P[o + 4] * q, P[o + 5] * q);
      parts[1].position.copy(b);
      parts[1].scale.setScalar(spec.radius);
      parts[1].material = material;
      const axis = this._axis.subVectors(b, a);
      const length = axis.length();
      const body = parts[2];
      body.material = material;
      body.visible = length > 1e-9;
      if (!body.visible) continue;
      body.position.addVectors(a, b).multiplyScalar(0.5);
      body.quaternion.setFromUnitVectors(this._up, axis.multiplyScalar(1 / length));
      body.scale.set(spec.radius, length, spec.radius);
    }
    const c = arrays.closest;
    const k = 7 * i;
    const hasClosest = arrays.closest_pair[i] >= 0;
    this.closestLine.visible = this.witnessA.visible = this.witnessB.visible = hasClosest;
    if (hasClosest) {
      this.witnessA.position.set(c[k], c[k + 1], c[k + 2]);
      this.witnessB.position.set(c[k + 3], c[k + 4], c[k + 5]);
      this.closestLine.geometry.setFromPoints([this.witnessA.position, this.witnessB.position]);
    }
    const place = (meshes, array) => {
      for (let h = 0; h < 2; ++h) {
        const j = 6 * i + 3 * h;
        const visible = Number.isFinite(array[j]);
        meshes[h].visible = visible;
        if (visible) meshes[h].position.set(array[j], array[j + 1], array[j + 2]);
      }
    };
    place(this.goals, arrays.goal);
    place(this.tracked, arrays.tracked);
    place(this.truth, arrays.truth);
  }

  // The pixel (CSS px in the canvas) where a point of W appears; null when behind the camera.
  project(p) {
    const v = new THREE.Vector3(...p).project(this.camera);
    if (v.z > 1) return null;
    const rect = this.canvas.getBoundingClientRect();
    return [(v.x + 1) / 2 * rect.width, (1 - v.y) / 2 * rect.height];
  }

  closestMidpoint(i) {
    const c = this.arrays.closest;
    const k = 7 * i;
    return [(c[k] + c[k + 3]) / 2, (c[k + 1] + c[k + 4]) / 2, (c[k + 2] + c[k + 5]) / 2 + 0.04];
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}
