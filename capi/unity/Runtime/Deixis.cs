// deixis for C#: the P/Invoke binding of the C API (capi/deixis.h, ABI 1)
// over the native library libdeixis (libdeixis.so, deixis.dll). It retargets
// a user's pointing and touching to their avatar in another room (ISMAR
// 2023, Kang et al.).
//
// Two layers: `Native` mirrors the header one to one (blittable structs laid
// out byte for byte as the C ones; tests/capi/csharp checks every offset),
// and `Model` / `Avatar` own the handles (SafeHandle: released by Dispose or
// the finaliser) and turn error codes into DeixisException, whose message
// carries the library's deixis_last_error. No exception crosses the native
// boundary: the library returns codes, only this file throws.
//
// Per frame (Avatar.Step*, PoseAt, LatestOutput) nothing here allocates
// managed memory; samples the library refuses (a NaN, time going back, a
// quaternion that is not unit length) are returned as a Status, not thrown,
// so that a tracking glitch does not cost an exception per frame.
//
// Threads: one Avatar is used by one thread at a time; a Model may be shared
// by any number of avatars on any threads. The last error is per thread, and
// this binding reads it on the thread of the failing call.
//
// Units and frames: every pose, point and root is in the convention chosen in
// AvatarSettings.convention (Convention.Model is Unity's own: left-handed,
// x right, y up, z forward, metres, so Unity's Vector3 and Quaternion go in
// as they are); inputs are in the user's room, outputs in the avatar's.
// Quaternions are x, y, z, w. Times are seconds on the caller's clock.
using System;
using System.Runtime.InteropServices;

namespace Deixis
{
    /// <summary>deixis_status. Negative values are errors; 0..2 are results.</summary>
    public enum Status : int
    {
        Ok = 0,
        SourceHeld = 1,          // ok; a frame ran with one source held at its last sample
        NoPoseYet = 2,           // pose query before the first network frame; outputs untouched
        ErrorNull = -1,          // a required pointer is NULL
        ErrorBadHandle = -2,     // not a live handle of the expected kind
        ErrorStructSize = -3,    // struct_size does not match the library's struct
        ErrorOutOfRange = -4,    // a setting or argument outside its documented range
        ErrorLoad = -5,          // a weights file or image could not be loaded
        ErrorNonFinite = -6,     // a NaN or infinity in an input: it was dropped
        ErrorTime = -7,          // a sample not newer than its source's last: dropped
        ErrorBadRotation = -8,   // a quaternion more than 1 % off unit length: dropped
        ErrorIk = -9,            // the IK refused a frame; the last pose stands
        ErrorInternal = -10      // a failure inside the library (out of memory at creation)
    }

    /// <summary>The caller's coordinate convention (deixis_convention).</summary>
    public enum Convention : int
    {
        Model = 0,  // = Unity: left-handed, x right, y up, z forward, metres
        OpenXR = 1, // right-handed, x right, y up, -z forward, metres
        Unreal = 2  // left-handed, x forward, y right, z up, centimetres
    }

    public enum Hand : int { Right = 0, Left = 1 }

    public enum Mode : int
    {
        Automatic = 0, // touching when the user's target is within 0.8 m x scale of the root
        Pointing = 1,
        Touching = 2
    }

    public enum IkSolver : int { Ccd = 0, Fabrik = 1 }

    public enum DeicticAction : int { Pointing = 0, Touching = 1 }

    /// <summary>A point or direction, float[3] in C; units and frame of the call's convention.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Vec3
    {
        public float x, y, z;
        public Vec3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; }
#if UNITY_5_3_OR_NEWER
        public static implicit operator UnityEngine.Vector3(Vec3 v) { return new UnityEngine.Vector3(v.x, v.y, v.z); }
        public static implicit operator Vec3(UnityEngine.Vector3 v) { return new Vec3(v.x, v.y, v.z); }
#endif
    }

    /// <summary>A rotation, float[4] x, y, z, w in C (unit length within 1 %).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Quat
    {
        public float x, y, z, w;
        public Quat(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; }
        public static Quat Identity { get { return new Quat(0f, 0f, 0f, 1f); } }
#if UNITY_5_3_OR_NEWER
        public static implicit operator UnityEngine.Quaternion(Quat q) { return new UnityEngine.Quaternion(q.x, q.y, q.z, q.w); }
        public static implicit operator Quat(UnityEngine.Quaternion q) { return new Quat(q.x, q.y, q.z, q.w); }
#endif
    }

    /// <summary>Position then rotation: the C API's float[7] head and wrist poses.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct PoseData
    {
        public Vec3 position;
        public Quat rotation;
        public PoseData(Vec3 position, Quat rotation) { this.position = position; this.rotation = rotation; }
    }

    /// <summary>A root in a room: x, y, z and the heading in degrees as the
    /// convention measures yaw (Model/Unity: about +y, 0 facing +z, 90 facing +x).
    /// float[4] in C.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct RootPlacement
    {
        public float x, y, z, yawDeg;
        public RootPlacement(float x, float y, float z, float yawDeg) { this.x = x; this.y = y; this.z = z; this.yawDeg = yawDeg; }
    }

    /// <summary>deixis_avatar_settings: set once per avatar. Start from
    /// AvatarSettings.Default() (the library's defaults).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AvatarSettings
    {
        public uint structSize;          // filled by Default()
        public Convention convention;
        public float userHeightM;         // 0.5 .. 2.5; default 1.70
        public float avatarHeightM;       // 0.5 .. 2.5, or 0: the user's (default)
        public Hand userHand;             // the avatar points with the same hand
        public Mode mode;
        public int calibrateUserRoot;     // 1 (default): from the first head sample; 0: userRoot
        public RootPlacement userRoot;    // the user's root in the user's room
        public RootPlacement avatarRoot;  // the avatar's root in its room; default 0, 0, 0, 0
        public IkSolver ikSolver;         // default CCD
        public int transitionFrames;      // target switches glide over this many network frames, 0 .. 300; default 15
        public float maxSourceLagS;       // a source this far behind the others is held; (0, 10]; default 0.2

        /// <summary>The library's defaults (deixis_avatar_settings_default).</summary>
        public static AvatarSettings Default()
        {
            AvatarSettings s = new AvatarSettings();
            DeixisException.Check(Native.deixis_avatar_settings_default(ref s), "deixis_avatar_settings_default");
            return s;
        }
    }

    /// <summary>deixis_tracking: new samples for one Avatar.Step, each source
    /// optional (has* = 1) with its own time stamp, in the user's room.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Tracking
    {
        public uint structSize;           // set by Avatar.Step
        public int hasHead;
        public double headTimeS;
        public Vec3 headPosition;         // between the eyes
        public Quat headRotation;
        public int hasWrist;
        public double wristTimeS;
        public Vec3 wristPosition;        // the pointing hand's wrist
        public Quat wristRotation;
        public int hasFingertip;
        public double fingertipTimeS;
        public Vec3 fingertipPosition;    // index fingertip

        public void SetHead(double timeS, Vec3 position, Quat rotation) { hasHead = 1; headTimeS = timeS; headPosition = position; headRotation = rotation; }
        public void SetWrist(double timeS, Vec3 position, Quat rotation) { hasWrist = 1; wristTimeS = timeS; wristPosition = position; wristRotation = rotation; }
        public void SetFingertip(double timeS, Vec3 position) { hasFingertip = 1; fingertipTimeS = timeS; fingertipPosition = position; }
    }

    /// <summary>deixis_effectors: the avatar's end effectors at a display
    /// time, in the avatar's room.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Effectors
    {
        public uint structSize;           // set by Avatar.PoseAt
        public DeicticAction action;
        public double timeS;
        public ulong networkFrame;        // index of the later network frame used
        public Vec3 headPosition;
        public Quat headRotation;
        public Vec3 wristPosition;
        public Quat wristRotation;
        public Vec3 fingertipPosition;
    }

    /// <summary>The C functions, one to one with deixis.h. Prefer Model and
    /// Avatar, which own the handles and check the codes.</summary>
    public static class Native
    {
        public const string Library = "deixis";  // libdeixis.so, deixis.dll, libdeixis.dylib
        public const int AbiVersion = 1;         // DEIXIS_ABI_VERSION of the header bound here

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int deixis_abi_version();
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr deixis_version();
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr deixis_last_error();

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_model_load_default(out ModelHandle model);
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_model_load_file([MarshalAs(UnmanagedType.LPStr)] string path, out ModelHandle model);
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_model_load_memory(byte[] data, UIntPtr size, out ModelHandle model);
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_model_release(IntPtr model);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_settings_default(ref AvatarSettings settings);
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_create(ModelHandle model, ref AvatarSettings settings, out AvatarHandle avatar);
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_destroy(IntPtr avatar);
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_reset(AvatarHandle avatar);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_step(AvatarHandle avatar, ref Tracking tracking, ref Vec3 userTarget, ref Vec3 avatarTarget);
        // avatars: raw handles (AvatarGroup keeps them alive); arrays of count elements.
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatars_step(IntPtr[] avatars, [In] Tracking[] trackings, [In] Vec3[] userTargets,
                                                        [In] Vec3[] avatarTargets, int count, [Out] Status[] statuses);
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_step_frame(AvatarHandle avatar, double timeS, ref PoseData headPose, ref PoseData wristPose,
                                                             ref Vec3 fingertip, ref Vec3 userTarget, ref Vec3 avatarTarget);

        // Joint arrays may be null; given, each holds jointCapacity joints (4 or 3 floats each).
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_pose_at(AvatarHandle avatar, double displayTimeS, ref Effectors effectors,
                                                          [Out] float[] jointLocalRotations, [Out] float[] jointWorldRotations,
                                                          [Out] float[] jointWorldPositions, int jointCapacity);
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_joint_count(AvatarHandle avatar, out int count);
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_joint_name(AvatarHandle avatar, int joint, out IntPtr name);
        // networkOutput: 21 floats or null.
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status deixis_avatar_latest_output(AvatarHandle avatar, [Out] float[] networkOutput, out Vec3 ikFingertip,
                                                                out Vec3 ikHead);

        /// <summary>The calling thread's last error message ("" if none).</summary>
        public static string LastError()
        {
            IntPtr p = deixis_last_error();
            return p == IntPtr.Zero ? "" : Marshal.PtrToStringAnsi(p);
        }
    }

    /// <summary>A deixis_model* (reference-counted in the library: an avatar keeps its model alive).</summary>
    public sealed class ModelHandle : SafeHandle
    {
        public ModelHandle() : base(IntPtr.Zero, true) { }
        public override bool IsInvalid { get { return handle == IntPtr.Zero; } }
        protected override bool ReleaseHandle() { return Native.deixis_model_release(handle) == Status.Ok; }
    }

    /// <summary>A deixis_avatar*.</summary>
    public sealed class AvatarHandle : SafeHandle
    {
        public AvatarHandle() : base(IntPtr.Zero, true) { }
        public override bool IsInvalid { get { return handle == IntPtr.Zero; } }
        protected override bool ReleaseHandle() { return Native.deixis_avatar_destroy(handle) == Status.Ok; }
    }

    /// <summary>A deixis call failed; Message names the call, the code and the
    /// library's own message (deixis_last_error).</summary>
    public sealed class DeixisException : Exception
    {
        public readonly Status Status;
        public readonly string NativeMessage;

        public DeixisException(Status status, string call, string nativeMessage)
            : base(call + " failed (" + status + "): " + nativeMessage)
        {
            Status = status;
            NativeMessage = nativeMessage;
        }

        /// <summary>Throws for any error code; returns the code otherwise.</summary>
        public static Status Check(Status status, string call)
        {
            if (status < Status.Ok) throw new DeixisException(status, call, Native.LastError());
            return status;
        }

        /// <summary>Throws for misuse (NULL, handle, size, range, internal);
        /// returns the code for a refused sample (NaN, time, rotation, IK),
        /// which the caller may count and carry on.</summary>
        public static Status CheckSample(Status status, string call)
        {
            switch (status)
            {
                case Status.ErrorNonFinite:
                case Status.ErrorTime:
                case Status.ErrorBadRotation:
                case Status.ErrorIk:
                    return status;
                default:
                    return Check(status, call);
            }
        }
    }

    /// <summary>Network weights, read-only once loaded; share one Model among
    /// any number of avatars and threads. Dispose when no new avatar needs it
    /// (existing avatars keep it alive).</summary>
    public sealed class Model : IDisposable
    {
        public readonly ModelHandle Handle;

        Model(ModelHandle handle) { Handle = handle; }

        /// <summary>The built-in model (inside libdeixis).</summary>
        public static Model LoadDefault()
        {
            CheckAbi();
            ModelHandle h;
            Status s = Native.deixis_model_load_default(out h);
            return Wrap(s, h, "deixis_model_load_default");
        }

        /// <summary>A weights file, JSON or binary (told apart by content).</summary>
        public static Model LoadFile(string path)
        {
            if (path == null) throw new ArgumentNullException("path");
            CheckAbi();
            ModelHandle h;
            Status s = Native.deixis_model_load_file(path, out h);
            return Wrap(s, h, "deixis_model_load_file(\"" + path + "\")");
        }

        /// <summary>A weights image in memory (e.g. a TextAsset's bytes); copied by the library.</summary>
        public static Model LoadMemory(byte[] data)
        {
            if (data == null) throw new ArgumentNullException("data");
            CheckAbi();
            ModelHandle h;
            Status s = Native.deixis_model_load_memory(data, (UIntPtr)data.Length, out h);
            return Wrap(s, h, "deixis_model_load_memory");
        }

        public void Dispose() { Handle.Dispose(); }

        static Model Wrap(Status s, ModelHandle h, string call)
        {
            if (s < Status.Ok)
            {
                string message = Native.LastError();
                if (h != null) h.SetHandleAsInvalid();
                throw new DeixisException(s, call, message);
            }
            return new Model(h);
        }

        static void CheckAbi()
        {
            int abi = Native.deixis_abi_version();
            if (abi != Native.AbiVersion)
                throw new DeixisException(Status.ErrorInternal, "deixis_abi_version",
                    "the library's ABI is " + abi + ", this binding's " + Native.AbiVersion);
        }
    }

    /// <summary>One retargeted avatar: takes the user's tracking at any rate,
    /// runs the network at 30 fps, and gives the avatar's pose at any display
    /// time. All native memory is taken in the constructor. One thread at a time.</summary>
    public sealed class Avatar : IDisposable
    {
        public const int NetworkOutputs = 21;
        static readonly uint TrackingSize = (uint)Marshal.SizeOf(typeof(Tracking));
        static readonly uint EffectorsSize = (uint)Marshal.SizeOf(typeof(Effectors));

        readonly AvatarHandle handle;
        readonly string[] jointNames;

        public Avatar(Model model, AvatarSettings settings)
        {
            if (model == null) throw new ArgumentNullException("model");
            AvatarHandle h;
            Status s = Native.deixis_avatar_create(model.Handle, ref settings, out h);
            if (s < Status.Ok)
            {
                string message = Native.LastError();
                if (h != null) h.SetHandleAsInvalid();
                throw new DeixisException(s, "deixis_avatar_create", message);
            }
            handle = h;
            int count;
            DeixisException.Check(Native.deixis_avatar_joint_count(handle, out count), "deixis_avatar_joint_count");
            jointNames = new string[count];
            for (int j = 0; j < count; ++j)
            {
                IntPtr name;
                DeixisException.Check(Native.deixis_avatar_joint_name(handle, j, out name), "deixis_avatar_joint_name");
                jointNames[j] = Marshal.PtrToStringAnsi(name);
            }
        }

        public AvatarHandle Handle { get { return handle; } }
        public int JointCount { get { return jointNames.Length; } }
        /// <summary>The skeleton's joint names ("Hips", "RightHand", ...), parents first.</summary>
        public string JointName(int joint) { return jointNames[joint]; }

        /// <summary>All three sources sampled at one time (user's room). Returns
        /// Ok or SourceHeld, or the code of a refused sample (it was dropped).</summary>
        public Status StepFrame(double timeS, PoseData head, PoseData wrist, Vec3 fingertip, Vec3 userTarget, Vec3 avatarTarget)
        {
            return DeixisException.CheckSample(
                Native.deixis_avatar_step_frame(handle, timeS, ref head, ref wrist, ref fingertip, ref userTarget, ref avatarTarget),
                "deixis_avatar_step_frame");
        }

        /// <summary>Sources with their own time stamps (see Tracking). Same results as StepFrame.</summary>
        public Status Step(ref Tracking tracking, Vec3 userTarget, Vec3 avatarTarget)
        {
            tracking.structSize = TrackingSize;
            return DeixisException.CheckSample(Native.deixis_avatar_step(handle, ref tracking, ref userTarget, ref avatarTarget),
                                               "deixis_avatar_step");
        }

        /// <summary>The avatar at a display time, interpolated between network
        /// frames (the newest held beyond it). Joint arrays may be null; given,
        /// they hold at least JointCount joints: local rotations (4 floats each,
        /// relative to the parent, identity = rest pose), world rotations (4),
        /// world positions (3). False before the first network frame.</summary>
        public bool PoseAt(double displayTimeS, ref Effectors effectors, float[] jointLocalRotations = null,
                           float[] jointWorldRotations = null, float[] jointWorldPositions = null)
        {
            int capacity = int.MaxValue;
            if (jointLocalRotations != null) capacity = Math.Min(capacity, jointLocalRotations.Length / 4);
            if (jointWorldRotations != null) capacity = Math.Min(capacity, jointWorldRotations.Length / 4);
            if (jointWorldPositions != null) capacity = Math.Min(capacity, jointWorldPositions.Length / 3);
            if (capacity == int.MaxValue) capacity = 0;
            effectors.structSize = EffectorsSize;
            Status s = DeixisException.Check(
                Native.deixis_avatar_pose_at(handle, displayTimeS, ref effectors, jointLocalRotations, jointWorldRotations,
                                             jointWorldPositions, capacity),
                "deixis_avatar_pose_at");
            return s != Status.NoPoseYet;
        }

        /// <summary>The newest network frame's raw output (21 floats in the
        /// avatar's root frame, or null) and the solved skeleton's fingertip and
        /// head in the avatar's room. False before the first network frame.</summary>
        public bool LatestOutput(float[] networkOutput, out Vec3 ikFingertip, out Vec3 ikHead)
        {
            if (networkOutput != null && networkOutput.Length < NetworkOutputs)
                throw new ArgumentException("needs " + NetworkOutputs + " floats", "networkOutput");
            Status s = DeixisException.Check(Native.deixis_avatar_latest_output(handle, networkOutput, out ikFingertip, out ikHead),
                                             "deixis_avatar_latest_output");
            return s != Status.NoPoseYet;
        }

        /// <summary>Forgets the history (samples and frames); settings stay.</summary>
        public void Reset() { DeixisException.Check(Native.deixis_avatar_reset(handle), "deixis_avatar_reset"); }

        public void Dispose() { handle.Dispose(); }
    }

    /// <summary>Avatars stepped together (deixis_avatars_step): a scene of many
    /// remote people. Their network frames run batched, each one's IK after
    /// it; each avatar ends as its own Avatar.Step would leave it, to float
    /// rounding. The avatars are fixed at construction (distinct, not
    /// disposed while the group is used); Step allocates no managed memory.</summary>
    public sealed class AvatarGroup
    {
        static readonly uint TrackingSize = (uint)Marshal.SizeOf(typeof(Tracking));
        readonly Avatar[] avatars;
        readonly IntPtr[] handles;
        readonly bool[] held;

        public AvatarGroup(params Avatar[] avatars)
        {
            if (avatars == null) throw new ArgumentNullException("avatars");
            this.avatars = (Avatar[])avatars.Clone();
            handles = new IntPtr[avatars.Length];
            held = new bool[avatars.Length];
        }

        public int Count { get { return avatars.Length; } }

        /// <summary>Avatar i takes trackings[i], userTargets[i] and avatarTargets[i]
        /// (each array Count long); statuses[i] gets what Avatar.Step would
        /// have returned. Throws for misuse (a disposed avatar, one listed
        /// twice, arrays of the wrong length); refused samples are statuses.</summary>
        public void Step(Tracking[] trackings, Vec3[] userTargets, Vec3[] avatarTargets, Status[] statuses)
        {
            int n = avatars.Length;
            if (trackings == null || userTargets == null || avatarTargets == null || statuses == null)
                throw new ArgumentNullException("trackings, userTargets, avatarTargets and statuses are required");
            if (trackings.Length < n || userTargets.Length < n || avatarTargets.Length < n || statuses.Length < n)
                throw new ArgumentException("each array needs " + n + " elements, one per avatar");
            try
            {
                for (int i = 0; i < n; ++i)
                {
                    held[i] = false;
                    avatars[i].Handle.DangerousAddRef(ref held[i]);
                    handles[i] = avatars[i].Handle.DangerousGetHandle();
                    trackings[i].structSize = TrackingSize;
                }
                DeixisException.Check(Native.deixis_avatars_step(handles, trackings, userTargets, avatarTargets, n, statuses),
                                      "deixis_avatars_step");
            }
            finally
            {
                for (int i = 0; i < n; ++i)
                    if (held[i]) avatars[i].Handle.DangerousRelease();
            }
        }
    }
}
