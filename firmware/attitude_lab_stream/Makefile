# Builds attitude_lab_stream.ino for the Arduino UNO (ATmega328P, 16 MHz)
# with Debian's AVR toolchain: gcc-avr, avr-libc and arduino-core-avr (the
# Arduino core and its Wire library), without the Arduino IDE.
#
#   make          build/attitude_lab_stream.hex, and print its size
#   make clean
#
# To flash, use the Arduino IDE (see the README) or, with avrdude:
#   avrdude -p m328p -c arduino -P /dev/ttyACM0 -b 115200 -U flash:w:build/attitude_lab_stream.hex

SKETCH  := attitude_lab_stream
AVR     ?= /usr/share/arduino/hardware/arduino/avr
CORE    := $(AVR)/cores/arduino
VARIANT := $(AVR)/variants/standard
WIRE    := $(AVR)/libraries/Wire/src
BUILD   := build

MCU   := atmega328p
F_CPU := 16000000L
CC    := avr-gcc
CXX   := avr-g++

# DECIMAL_DIG: gcc-avr 5.4's float.h lacks it, which the core's headers need.
CPPFLAGS := -mmcu=$(MCU) -DF_CPU=$(F_CPU) -DARDUINO=10807 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR \
            -DDECIMAL_DIG=__DECIMAL_DIG__ -I$(CORE) -I$(VARIANT) -I$(WIRE) -I$(WIRE)/utility \
            -Os -Wall -ffunction-sections -fdata-sections -MMD
CFLAGS   := -std=gnu11
CXXFLAGS := -std=gnu++11 -fno-exceptions -fno-threadsafe-statics
LDFLAGS  := -mmcu=$(MCU) -Os -Wl,--gc-sections

CORE_SOURCES := $(wildcard $(CORE)/*.c $(CORE)/*.cpp $(CORE)/*.S) $(WIRE)/Wire.cpp $(WIRE)/utility/twi.c
CORE_OBJECTS := $(patsubst $(AVR)/%,$(BUILD)/%.o,$(CORE_SOURCES))

all: $(BUILD)/$(SKETCH).hex
	avr-size $(BUILD)/$(SKETCH).elf

# The IDE compiles a sketch as C++ after including Arduino.h; so does this.
$(BUILD)/$(SKETCH).cpp: $(SKETCH).ino
	@mkdir -p $(@D)
	printf '#include <Arduino.h>\n#line 1 "$(SKETCH).ino"\n' > $@
	cat $< >> $@

$(BUILD)/$(SKETCH).o: $(BUILD)/$(SKETCH).cpp
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c $< -o $@

$(BUILD)/%.c.o: $(AVR)/%.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(BUILD)/%.cpp.o: $(AVR)/%.cpp
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c $< -o $@

$(BUILD)/%.S.o: $(AVR)/%.S
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) -x assembler-with-cpp -c $< -o $@

$(BUILD)/$(SKETCH).elf: $(BUILD)/$(SKETCH).o $(CORE_OBJECTS)
	$(CC) $(LDFLAGS) $^ -o $@ -lm

$(BUILD)/$(SKETCH).hex: $(BUILD)/$(SKETCH).elf
	avr-objcopy -O ihex -R .eeprom $< $@

clean:
	rm -rf $(BUILD)

.PHONY: all clean
-include $(wildcard $(BUILD)/*.d $(BUILD)/*/*.d $(BUILD)/*/*/*.d $(BUILD)/*/*/*/*.d $(BUILD)/*/*/*/*/*.d)
