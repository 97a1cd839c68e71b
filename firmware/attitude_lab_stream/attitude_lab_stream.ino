// Attitude Lab stream: reads the SparkFun 9DOF Sensor Stick (ADXL345,
// HMC5883L, ITG-3200) on an Arduino UNO and prints the lab's capture format,
// one line per sample:
//
//   ax,ay,az,mx,my,mz,gx,gy,gz,dt
//
// raw counts in each chip's own axes, and dt = milliseconds since the
// previous sample. At start it prints one comment line,
//   # attitude-lab stream v1 ...
// naming the rate and units, which Attitude Lab reads and otherwise ignores.
//
// Wiring (the stick's I2C header): GND-GND, VCC-3.3V, SDA-A4, SCL-A5.
// Serial: 115200 baud, 8N1. Sample rate: 30 Hz (33 ms), as in the lab.

#include <Wire.h>

const unsigned long BAUD_RATE = 115200;
const unsigned long SAMPLE_PERIOD_MS = 33;  // about 30 Hz

// I2C addresses on the Sensor Stick.
const uint8_t ADXL345 = 0x53;   // accelerometer (SDO/ALT ADDRESS low)
const uint8_t HMC5883L = 0x1E;  // magnetometer
const uint8_t ITG3200 = 0x68;   // gyroscope (AD0 low)

unsigned long lastSampleMs = 0;

void writeRegister(uint8_t device, uint8_t reg, uint8_t value) {
  Wire.beginTransmission(device);
  Wire.write(reg);
  Wire.write(value);
  Wire.endTransmission();
}

// Reads `count` consecutive registers from `reg` (the three chips
// auto-increment). Returns false when the chip does not answer.
bool readRegisters(uint8_t device, uint8_t reg, uint8_t *buffer, uint8_t count) {
  Wire.beginTransmission(device);
  Wire.write(reg);
  if (Wire.endTransmission(false) != 0) return false;
  if (Wire.requestFrom(device, count) != count) return false;
  for (uint8_t i = 0; i < count; i++) buffer[i] = Wire.read();
  return true;
}

bool chipAnswers(uint8_t device) {
  Wire.beginTransmission(device);
  return Wire.endTransmission() == 0;
}

void setupAccelerometer() {
  writeRegister(ADXL345, 0x31, 0x08);  // DATA_FORMAT: FULL_RES, ±2 g: 256 LSB/g (3.9 mg/LSB)
  writeRegister(ADXL345, 0x2C, 0x0A);  // BW_RATE: 100 Hz output rate (50 Hz bandwidth)
  writeRegister(ADXL345, 0x2D, 0x08);  // POWER_CTL: measure
}

void setupMagnetometer() {
  writeRegister(HMC5883L, 0x00, 0x70);  // CRA: 8 samples averaged, 15 Hz output, normal bias
  writeRegister(HMC5883L, 0x01, 0x20);  // CRB: gain 1090 LSB/gauss (±1.3 G), the default
  writeRegister(HMC5883L, 0x02, 0x00);  // MODE: continuous measurement
}

void setupGyroscope() {
  writeRegister(ITG3200, 0x3E, 0x80);  // PWR_MGM: reset
  delay(5);
  writeRegister(ITG3200, 0x3E, 0x01);  // PWR_MGM: clock from the x gyro's PLL
  writeRegister(ITG3200, 0x15, 0x09);  // SMPLRT_DIV: 1 kHz / (9 + 1) = 100 Hz
  writeRegister(ITG3200, 0x16, 0x1B);  // DLPF_FS: FS_SEL = 3 (±2000 °/s, 14.375 LSB per °/s), 42 Hz low-pass
}

void printStreamHeader() {
  Serial.println(F("# attitude-lab stream v1 rate_hz=30 baud=115200 columns=ax,ay,az,mx,my,mz,gx,gy,gz,dt "
                   "units=counts,dt_ms_since_previous accelerometer=ADXL345,256_lsb_per_g,100Hz "
                   "magnetometer=HMC5883L,1090_lsb_per_gauss,15Hz gyroscope=ITG-3200,14.375_lsb_per_deg_s,100Hz,dlpf_42Hz"));
  const uint8_t chips[3] = {ADXL345, HMC5883L, ITG3200};
  const char *names[3] = {"ADXL345", "HMC5883L", "ITG-3200"};
  for (uint8_t i = 0; i < 3; i++) {
    if (!chipAnswers(chips[i])) {
      Serial.print(F("# error: no answer from the "));
      Serial.print(names[i]);
      Serial.println(F(" on I2C: check the wiring (SDA-A4, SCL-A5, 3.3 V)"));
    }
  }
}

void printSample(unsigned long intervalMs) {
  uint8_t a[6], m[6], g[6];
  bool ok = readRegisters(ADXL345, 0x32, a, 6) && readRegisters(HMC5883L, 0x03, m, 6) && readRegisters(ITG3200, 0x1D, g, 6);
  if (!ok) {
    Serial.println(F("# error: a sensor did not answer; sample skipped"));
    return;
  }
  // ADXL345: little-endian x, y, z.
  int16_t ax = (int16_t)((a[1] << 8) | a[0]);
  int16_t ay = (int16_t)((a[3] << 8) | a[2]);
  int16_t az = (int16_t)((a[5] << 8) | a[4]);
  // HMC5883L: big-endian, in the order x, z, y.
  int16_t mx = (int16_t)((m[0] << 8) | m[1]);
  int16_t mz = (int16_t)((m[2] << 8) | m[3]);
  int16_t my = (int16_t)((m[4] << 8) | m[5]);
  // ITG-3200: big-endian x, y, z.
  int16_t gx = (int16_t)((g[0] << 8) | g[1]);
  int16_t gy = (int16_t)((g[2] << 8) | g[3]);
  int16_t gz = (int16_t)((g[4] << 8) | g[5]);

  Serial.print(ax); Serial.print(',');
  Serial.print(ay); Serial.print(',');
  Serial.print(az); Serial.print(',');
  Serial.print(mx); Serial.print(',');
  Serial.print(my); Serial.print(',');
  Serial.print(mz); Serial.print(',');
  Serial.print(gx); Serial.print(',');
  Serial.print(gy); Serial.print(',');
  Serial.print(gz); Serial.print(',');
  Serial.println(intervalMs);
}

void setup() {
  Serial.begin(BAUD_RATE);
  Wire.begin();
  Wire.setClock(400000);
  setupAccelerometer();
  setupMagnetometer();
  setupGyroscope();
  delay(100);  // let the first conversions finish
  printStreamHeader();
  lastSampleMs = millis();
}

void loop() {
  unsigned long now = millis();
  if (now - lastSampleMs < SAMPLE_PERIOD_MS) return;
  unsigned long interval = now - lastSampleMs;
  lastSampleMs = now;
  printSample(interval);
}
