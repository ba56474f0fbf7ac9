"""The live microphone path, with the sound card replaced: this machine has no input device.

A stand-in for the ``sounddevice`` module plays an espeak-ng recording into the callback
from its own thread at the device's own rate (44.1 kHz), in blocks of the size asked for, as
PortAudio does. Everything after the callback is the real code: the queue, the streaming
resampler, the endpointer, the recognizer, ``facilitator listen`` and the app's voice input.
"""

import json
import os
import signal
import sys
import threading
import time
import types

import numpy as np
from scipy.signal import resample_poly
from test_speech_recognizer import espeak

from facilitator.cli.main import main
from facilitator.plugins import default_host
from facilitator.speech.audio import Microphone, read_wav
from facilitator.speech.grammar import players_of
from facilitator.tui.voice import VoiceInput

DEVICE_RATE = 44100


class PortAudioError(Exception):
    """What sounddevice raises for device errors."""


def fake_sounddevice(samples: np.ndarray, *, then=None) -> types.ModuleType:
    """A ``sounddevice`` whose only input device plays ``samples`` (at 44.1 kHz), then
    silence; ``then`` is called from the device thread once the samples have been played."""
    module = types.ModuleType("sounddevice")
    module.PortAudioError = PortAudioError

    def query_devices(device=None, kind=None):
        if device not in (None, 0, "test microphone"):
            raise ValueError(f"no device {device!r}")
        return {"name": "test microphone", "default_samplerate": float(DEVICE_RATE)}

    def check_input_settings(device=None, samplerate=None, channels=None, dtype=None):
        if samplerate != DEVICE_RATE:
            raise PortAudioError("Invalid sample rate")

    class InputStream:
        def __init__(self, *, device, samplerate, channels, dtype, blocksize, callback):
            assert (samplerate, channels, dtype) == (DEVICE_RATE, 1, "int16")
            self.blocksize, self.callback = blocksize, callback
            self.running = threading.Event()

        def start(self):
            self.running.set()
            threading.Thread(target=self._play, daemon=True).start()

        def _play(self):
            silence = np.zeros(DEVICE_RATE * 3, np.int16)
            audio = np.concatenate([samples, silence])
            for i in range(0, len(audio), self.blocksize):
                if not self.running.is_set():
                    return
                block = audio[i : i + self.blocksize]
                self.callback(block.reshape(-1, 1), len(block), None, None)
                # Four times faster than a real device: the decoder keeps up even on a busy
                # machine, so nothing waits in the queue when Ctrl+C comes.
                time.sleep(len(block) / DEVICE_RATE / 4)
                if then is not None and i <= len(samples) < i + self.blocksize:
                    threading.Timer(0.5, then).start()
            while self.running.is_set():  # a device records until it is stopped
                time.sleep(0.01)

        def stop(self):
            self.running.clear()

        def close(self):
            pass

    module.query_devices = query_devices
    module.check_input_settings = check_input_settings
    module.InputStream = InputStream
    return module


def spoken(tmp_path, *texts: str) -> np.ndarray:
    """``texts`` spoken by espeak-ng, a second apart, as the device would record them."""
    gap = np.zeros(16000, np.int16)
    parts = [p for t in texts for p in (read_wav(espeak(tmp_path, t)), gap)]
    audio = np.concatenate([gap, *parts]).astype(float)
    return np.clip(resample_poly(audio, 441, 160), -32768, 32767).astype(np.int16)


def test_the_microphone_delivers_16_khz_blocks_from_a_44_khz_device(tmp_path, monkeypatch):
    audio = spoken(tmp_path, "call a number")
    monkeypatch.setitem(sys.modules, "sounddevice", fake_sounddevice(audio))
    with Microphone() as microphone:
        assert microphone.name == "test microphone" and microphone.rate == DEVICE_RATE
        received = 0
        for block in microphone.blocks():
            assert block.dtype == np.int16
            received += len(block)
            if received >= len(audio) * 16000 // DEVICE_RATE:
                microphone.stop()
    assert microphone.dropped == 0


def test_listen_without_wav_prints_what_the_microphone_heard(tmp_path, monkeypatch, capsys):
    audio = spoken(tmp_path, "go to player two", "yes")

    def ctrl_c() -> None:
        os.kill(os.getpid(), signal.SIGINT)

    module = fake_sounddevice(audio, then=ctrl_c)  # Ctrl+C once it has all been said
    monkeypatch.setitem(sys.modules, "sounddevice", module)
    code = main(["listen", "bingo"])
    out, err = capsys.readouterr()
    assert code == 130 and "listening on 'test microphone'" in err
    lines = [json.loads(line) for line in out.splitlines()]
    assert [line["source"] for line in lines] == ["microphone", "microphone"]
    assert lines[0]["command"] == {"behavior": "navigate_to_user", "target": "p2"}
    assert lines[1]["control"] == "yes"
    assert all(line["latency_ms"] is not None for line in lines)


def test_the_apps_voice_input_hears_one_command_from_the_microphone(tmp_path, monkeypatch):
    audio = spoken(tmp_path, "tell a joke")
    monkeypatch.setitem(sys.modules, "sounddevice", fake_sounddevice(audio))
    activity = default_host().activity("bingo")
    users = activity.simulator().reset(seed=0, players=4).users
    result = VoiceInput().listen(activity.repertoire(), users)
    assert result.source == "microphone" and result.command.behavior == "joke"
    assert players_of(users)  # the grammar was built for this session's players


def test_an_unknown_device_is_one_line(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "sounddevice", fake_sounddevice(np.zeros(10, np.int16)))
    assert main(["listen", "bingo", "--device", "studio"]) == 2
    err = capsys.readouterr().err
    assert "no microphone: device 'studio'" in err and err.count("\n") == 1
