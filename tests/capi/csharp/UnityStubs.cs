// A stand-in for the few UnityEngine types the Unity package's sample uses,
// so that the sample (and Deixis.cs with UNITY_5_3_OR_NEWER) compiles and
// runs outside Unity: names and signatures follow Unity's scripting
// reference, and the maths is Unity's (quaternions x, y, z, w composed as
// Hamilton products; Euler(0, y, 0) turns +z towards +x; FromToRotation the
// shortest arc; a Transform's world pose is its parents' chain). Only what
// SampleTest.cs and DeixisAvatarDriver.cs touch is here.
using System;
using System.Collections.Generic;

namespace UnityEngine
{
    public class Object
    {
        public static implicit operator bool(Object o) { return !ReferenceEquals(o, null); }
    }

    public class Component : Object
    {
        public Transform ownTransform;
        public Transform transform { get { return ownTransform; } }
    }

    public class Behaviour : Component
    {
        bool isEnabled = true;
        public bool enabled { get { return isEnabled; } set { isEnabled = value; } }
    }

    public class MonoBehaviour : Behaviour { }

    public class Avatar : Object { }  // as in Unity: the sample must say Deixis.Avatar

    public class TextAsset : Object
    {
        public byte[] bytes { get { return new byte[0]; } }
    }

    public class Transform : Component
    {
        public Transform parent;
        public Vector3 localPosition;
        public Quaternion localRotation = Quaternion.identity;

        public Transform() { ownTransform = this; }

        public Vector3 position
        {
            get { return parent == null ? localPosition : parent.position + parent.rotation * localPosition; }
            set { localPosition = parent == null ? value : Quaternion.Inverse(parent.rotation) * (value - parent.position); }
        }

        public Quaternion rotation
        {
            get { return parent == null ? localRotation : parent.rotation * localRotation; }
            // Unity keeps a transform's rotation unit length.
            set { localRotation = Quaternion.Normalize(parent == null ? value : Quaternion.Inverse(parent.rotation) * value); }
        }

        // Only the heading is used (and only headings are set by the test).
        public Vector3 eulerAngles
        {
            get
            {
                Vector3 f = rotation * new Vector3(0f, 0f, 1f);
                float yaw = (float)(Math.Atan2(f.x, f.z) * 180.0 / Math.PI);
                return new Vector3(0f, yaw < 0f ? yaw + 360f : yaw, 0f);
            }
        }

        public Vector3 up { get { return rotation * new Vector3(0f, 1f, 0f); } }
    }

    public class Animator : Behaviour
    {
        public readonly Dictionary<HumanBodyBones, Transform> bones = new Dictionary<HumanBodyBones, Transform>();
        public bool isHuman { get { return true; } }
        public Transform GetBoneTransform(HumanBodyBones bone)
        {
            Transform t;
            return bones.TryGetValue(bone, out t) ? t : null;
        }
    }

    public enum HumanBodyBones
    {
        Hips, LeftUpperLeg, RightUpperLeg, LeftLowerLeg, RightLowerLeg, LeftFoot, RightFoot, Spine, Chest, Neck, Head,
        LeftShoulder, RightShoulder, LeftUpperArm, RightUpperArm, LeftLowerArm, RightLowerArm, LeftHand, RightHand,
        LeftToes, RightToes, LeftEye, RightEye, Jaw, LeftThumbProximal, LeftThumbIntermediate, LeftThumbDistal,
        LeftIndexProximal, LeftIndexIntermediate, LeftIndexDistal, LeftMiddleProximal, LeftMiddleIntermediate,
        LeftMiddleDistal, LeftRingProximal, LeftRingIntermediate, LeftRingDistal, LeftLittleProximal,
        LeftLittleIntermediate, LeftLittleDistal, RightThumbProximal, RightThumbIntermediate, RightThumbDistal,
        RightIndexProximal, RightIndexIntermediate, RightIndexDistal, RightMiddleProximal, RightMiddleIntermediate,
        RightMiddleDistal, RightRingProximal, RightRingIntermediate, RightRingDistal, RightLittleProximal,
        RightLittleIntermediate, RightLittleDistal, UpperChest, LastBone
    }

    public struct Vector3
    {
        public float x, y, z;
        public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; }
        public static Vector3 zero { get { return new Vector3(0f, 0f, 0f); } }
        public float magnitude { get { return (float)Math.Sqrt(x * x + y * y + z * z); } }
        public static Vector3 operator +(Vector3 a, Vector3 b) { return new Vector3(a.x + b.x, a.y + b.y, a.z + b.z); }
        public static Vector3 operator -(Vector3 a, Vector3 b) { return new Vector3(a.x - b.x, a.y - b.y, a.z - b.z); }
        public static Vector3 operator *(float d, Vector3 a) { return new Vector3(d * a.x, d * a.y, d * a.z); }
        public static Vector3 operator *(Vector3 a, float d) { return d * a; }
        public static float Dot(Vector3 a, Vector3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
        public static Vector3 Cross(Vector3 a, Vector3 b)
        {
            return new Vector3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
        }
        public static float Angle(Vector3 a, Vector3 b) { return (float)AngleDegrees(a, b); }
        // atan2(|a x b|, a . b) in double: exact near 0 and 180 degrees, where acos is not (not in Unity).
        public static double AngleDegrees(Vector3 a, Vector3 b)
        {
            double cx = (double)a.y * b.z - (double)a.z * b.y, cy = (double)a.z * b.x - (double)a.x * b.z,
                   cz = (double)a.x * b.y - (double)a.y * b.x;
            double dot = (double)a.x * b.x + (double)a.y * b.y + (double)a.z * b.z;
            return Math.Atan2(Math.Sqrt(cx * cx + cy * cy + cz * cz), dot) * 180.0 / Math.PI;
        }
    }

    public struct Quaternion
    {
        public float x, y, z, w;
        public Quaternion(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; }
        public static Quaternion identity { get { return new Quaternion(0f, 0f, 0f, 1f); } }

        public static Quaternion AngleAxis(float degrees, Vector3 axis)
        {
            double h = degrees * Math.PI / 360.0, n = axis.magnitude;
            float s = (float)(Math.Sin(h) / n);
            return new Quaternion(axis.x * s, axis.y * s, axis.z * s, (float)Math.Cos(h));
        }

        // Unity applies z, then x, then y; the sample only turns about y.
        public static Quaternion Euler(float x, float y, float z)
        {
            return AngleAxis(y, new Vector3(0f, 1f, 0f)) * AngleAxis(x, new Vector3(1f, 0f, 0f)) * AngleAxis(z, new Vector3(0f, 0f, 1f));
        }

        public static Quaternion Inverse(Quaternion q) { return new Quaternion(-q.x, -q.y, -q.z, q.w); }

        public static Quaternion Normalize(Quaternion q)
        {
            double n = Math.Sqrt((double)q.x * q.x + (double)q.y * q.y + (double)q.z * q.z + (double)q.w * q.w);
            return new Quaternion((float)(q.x / n), (float)(q.y / n), (float)(q.z / n), (float)(q.w / n));
        }

        public static Quaternion FromToRotation(Vector3 from, Vector3 to)
        {
            Vector3 axis = Vector3.Cross(from, to);
            double angle = Vector3.AngleDegrees(from, to);
            if (axis.magnitude < 1e-9f * from.magnitude * to.magnitude)
            {
                if (angle < 90.0) return identity;
                axis = Vector3.Cross(from, Math.Abs(from.x) < 0.9f * from.magnitude ? new Vector3(1f, 0f, 0f) : new Vector3(0f, 1f, 0f));
            }
            return AngleAxis((float)angle, axis);
        }

        public static Quaternion operator *(Quaternion a, Quaternion b)
        {
            return new Quaternion(a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                                  a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                                  a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
                                  a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z);
        }

        public static Vector3 operator *(Quaternion q, Vector3 v)
        {
            // v + 2 w (u x v) + 2 u x (u x v), u = the vector part
            var u = new Vector3(q.x, q.y, q.z);
            Vector3 t = 2f * Vector3.Cross(u, v);
            return v + q.w * t + Vector3.Cross(u, t);
        }
    }

    public static class Time
    {
        public static double unscaledTimeAsDouble;  // set by the test, a property in Unity
    }

    public static class Debug
    {
        public static int errors;
        public static void LogError(object message, Object context)
        {
            ++errors;
            Console.Error.WriteLine("Debug.LogError: " + message);
        }
    }

    [AttributeUsage(AttributeTargets.Field)]
    public sealed class HeaderAttribute : Attribute
    {
        public HeaderAttribute(string header) { }
    }

    [AttributeUsage(AttributeTargets.Field)]
    public sealed class TooltipAttribute : Attribute
    {
        public TooltipAttribute(string tooltip) { }
    }

    [AttributeUsage(AttributeTargets.Class)]
    public sealed class DisallowMultipleComponent : Attribute { }
}
