// The first-person camera (README, "Looking at a bake"): yaw about +Y, then pitch about the camera's
// right axis, pitch clamped to ±89.9°. yaw = 0 looks along −Z; positive yaw turns left.
export const PITCH_LIMIT = (89.9 * Math.PI) / 180;

export class FirstPersonCamera {
  constructor(position = [0, 0, 0], yaw = 0, pitch = 0) {
    this.position = [...position];
    this.yaw = yaw;
    this.setPitch(pitch);
  }

  setPitch(pitch) {
    this.pitch = Math.min(PITCH_LIMIT, Math.max(-PITCH_LIMIT, pitch));
  }

  turn(dYaw, dPitch) {
    this.yaw += dYaw;
    this.setPitch(this.pitch + dPitch);
  }

  lookAt(target) {
    const d = target.map((t, i) => t - this.position[i]);
    const n = Math.hypot(...d);
    this.yaw = Math.atan2(-d[0], -d[2]);
    this.setPitch(Math.asin(d[1] / n));
  }

  forward() {
    const c = Math.cos(this.pitch);
    return [-Math.sin(this.yaw) * c, Math.sin(this.pitch), -Math.cos(this.yaw) * c];
  }

  right() {
    return [Math.cos(this.yaw), 0, -Math.sin(this.yaw)];
  }

  move(forwardAmount, rightAmount) {
    const f = this.forward();
    const r = this.right();
    for (let i = 0; i < 3; i++) this.position[i] += forwardAmount * f[i] + rightAmount * r[i];
  }

  // Onto a three.js camera: Euler order YXZ is yaw first, then pitch about the new right axis.
  apply(camera) {
    camera.position.set(...this.position);
    camera.rotation.set(this.pitch, this.yaw, 0, "YXZ");
    camera.updateMatrixWorld();
  }
}
