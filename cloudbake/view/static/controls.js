// Keyboard and mouse → the first-person camera. WASD or the arrow keys move (W / up: along
// the view direction), Shift moves SPEED_MODIFIER times faster; the mouse turns the view with
// pointer lock (click the page), or while a button is held where pointer lock is refused.
export const SPEED_MODIFIER = 5;
export const RADIANS_PER_PIXEL = 0.0025;

const MOVES = {
  KeyW: [1, 0], ArrowUp: [1, 0], KeyS: [-1, 0], ArrowDown: [-1, 0],
  KeyA: [0, -1], ArrowLeft: [0, -1], KeyD: [0, 1], ArrowRight: [0, 1],
};

export class Controls {
  constructor(canvas, camera, speed) {
    this.camera = camera;
    this.speed = speed;  // metres per second
    this.held = new Set();
    this.fast = false;
    this.dragging = false;
    this.mouse = null;  // last cursor position in the canvas, for picking
    window.addEventListener("keydown", (e) => this.key(e, true));
    window.addEventListener("keyup", (e) => this.key(e, false));
    window.addEventListener("blur", () => this.held.clear());
    canvas.addEventListener("mousedown", () => {
      this.dragging = true;
      canvas.requestPointerLock?.()?.catch?.(() => {});
    });
    window.addEventListener("mouseup", () => { this.dragging = false; });
    canvas.addEventListener("mousemove", (e) => this.look(e, canvas));
  }

  key(event, down) {
    if (event.code === "ShiftLeft" || event.code === "ShiftRight") this.fast = down;
    if (!(event.code in MOVES)) return;
    event.preventDefault();
    if (down) this.held.add(event.code); else this.held.delete(event.code);
  }

  look(event, canvas) {
    const rect = canvas.getBoundingClientRect();
    const locked = document.pointerLockElement === canvas;
    // Under pointer lock the cursor is hidden: the cloud at the screen's centre is picked.
    this.mouse = locked ? [rect.width / 2, rect.height / 2]
      : [event.clientX - rect.left, event.clientY - rect.top];
    if (!locked && !this.dragging) return;
    this.camera.turn(-event.movementX * RADIANS_PER_PIXEL, -event.movementY * RADIANS_PER_PIXEL);
  }

  update(seconds) {
    let forward = 0;
    let right = 0;
    for (const code of this.held) {
      forward += MOVES[code][0];
      right += MOVES[code][1];
    }
    const step = this.speed * seconds * (this.fast ? SPEED_MODIFIER : 1);
    if (forward || right) this.camera.move(forward * step, right * step);
  }
}
