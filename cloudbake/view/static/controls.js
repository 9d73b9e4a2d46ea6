// Keyboard and mouse → the first-person camera. WASD or the arrow keys move (W / up: along
// the view direction), Shift moves SPEED_MODIFIER times faster; the mouse turns the view with
// pointer lock (click the page), or while a button is held where pointer lock is refused.
export const SPEED_MODIFIER = 5;
export const RADIANS_PER_PIXEL = 0.0025;

const MOVES = {
  KeyW: [1, 0], ArrowUp: [1, 0], KeyS: [-1, 0], ArrowDown: [-1, 0],
  KeyA: [0, -1], ArrowLeft: [0, -1], KeyD: [0, 1], ArrowRight: [0, 1],
};

// Its listeners follow three.js's PointerLockControls: bound once, added by connect(),
// removed by disconnect(); dispose() disconnects.
export class Controls {
  constructor(canvas, camera, speed) {
    this.camera = camera;
    this.speed = speed;  // metres per second
    this.held = new Set();
    this.fast = false;
    this.dragging = false;
    this.mouse = null;  // last cursor position in the canvas, for picking
    this.domElement = null;
    this._onKeyDown = (e) => this.key(e, true);
    this._onKeyUp = (e) => this.key(e, false);
    this._onBlur = () => this.held.clear();
    this._onMouseDown = () => {
      this.dragging = true;
      this.domElement.requestPointerLock?.()?.catch?.(() => {});
    };
    this._onMouseUp = () => { this.dragging = false; };
    this._onMouseMove = (e) => this.look(e, this.domElement);
    this.connect(canvas);
  }

  // Keys and buttons on the window (wherever the focus is), the cursor on `element`.
  connect(element) {
    if (this.domElement !== null) this.disconnect();
    this.domElement = element;
    const view = element.ownerDocument.defaultView;
    view.addEventListener("keydown", this._onKeyDown);
    view.addEventListener("keyup", this._onKeyUp);
    view.addEventListener("blur", this._onBlur);
    view.addEventListener("mouseup", this._onMouseUp);
    element.addEventListener("mousedown", this._onMouseDown);
    element.addEventListener("mousemove", this._onMouseMove);
  }

  disconnect() {
    if (this.domElement === null) return;
    const view = this.domElement.ownerDocument.defaultView;
    view.removeEventListener("keydown", this._onKeyDown);
    view.removeEventListener("keyup", this._onKeyUp);
    view.removeEventListener("blur", this._onBlur);
    view.removeEventListener("mouseup", this._onMouseUp);
    this.domElement.removeEventListener("mousedown", this._onMouseDown);
    this.domElement.removeEventListener("mousemove", this._onMouseMove);
    this.domElement = null;
    this.held.clear();  // a key held at the time would otherwise move the camera for ever
    this.dragging = false;
  }

  dispose() {
    this.disconnect();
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
